// NTU RGB+D .skeleton text (datasets/ntu_skeleton.hpp).
#include "fuzz_target.hpp"
#include "oad2d/datasets/ntu_skeleton.hpp"

OAD2D_FUZZ_TARGET(oad2d::datasets::parse_ntu_skeleton(bytes, "fuzz.skeleton"))
