#pragma once
// NTU RGB+D videos as a real-video benchmark: a folder of RGB videos named by the dataset's
// convention (S###C###P###R###A###_rgb.avi) → an eval-videos manifest (eval/video_manifest.hpp)
// whose labels come from the names and whose tags are the same protocols and subsets as the
// skeleton reader's (datasets/ntu_splits.hpp), so that eval-videos prints its table per
// protocol split, camera, performer, action and subset.
//
// Rows: one per video whose action the detector knows (detect::class_for_ntu_action: the
// 12 NTU-MC conditions and the ordinary actions the paper's binary table uses); label
// "normal" or the condition (A043 → "fall"). Tags: split (the --protocol's train/test), xsub,
// xview (NTU-60 only), xset (NTU-120 only), setup, camera, performer, action, class, and
// subset (mc-half, mc or normal). Files whose names do not follow the convention are counted
// and skipped. An empty folder (no NTU video) is an InputError.
//
//   auto m = oad2d::train::ntu_video_manifest("/data/nturgb+d_rgb", NtuDataset::NTU120, NtuProtocol::CrossSubject);
//   oad2d::write_file_atomic("ntu.tsv", m.tsv);
#include <string>

#include "oad2d/datasets/ntu_splits.hpp"

namespace oad2d::train {

struct NtuVideoManifest {
  std::string tsv;
  int rows = 0, skipped_names = 0, skipped_actions = 0;
};

NtuVideoManifest ntu_video_manifest(const std::string& folder, datasets::NtuDataset dataset,
                                    datasets::NtuProtocol protocol);

}  // namespace oad2d::train
