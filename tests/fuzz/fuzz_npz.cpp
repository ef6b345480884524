// .npz archives: zip directory, stored and deflated members, each an .npy (core/npy.hpp).
#include "fuzz_target.hpp"
#include "oad2d/core/npy.hpp"

OAD2D_FUZZ_TARGET(oad2d::npz::parse(bytes, "fuzz.npz"))
