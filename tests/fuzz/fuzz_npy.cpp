// .npy headers and payloads (core/npy.hpp).
#include "fuzz_target.hpp"
#include "oad2d/core/npy.hpp"

OAD2D_FUZZ_TARGET(oad2d::npy::parse(bytes, "fuzz.npy"))
