// HumanML3D caption files: "caption#tokens#start#end" lines (datasets/humanml3d_dataset.hpp).
#include "fuzz_target.hpp"
#include "oad2d/datasets/humanml3d_dataset.hpp"

OAD2D_FUZZ_TARGET(oad2d::datasets::parse_captions(bytes, "fuzz.txt"))
