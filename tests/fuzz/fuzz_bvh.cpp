// BVH hierarchies and motion blocks (datasets/bvh.hpp).
#include "fuzz_target.hpp"
#include "oad2d/datasets/bvh.hpp"

OAD2D_FUZZ_TARGET(oad2d::datasets::parse_bvh(bytes, "fuzz.bvh"))
