// oad2d ntu-video-manifest DIR --out M.tsv [--dataset ntu60|ntu120] [--protocol xsub|xview|xset]
//
// A folder of NTU RGB+D RGB videos (S###C###P###R###A###_rgb.avi) → an eval-videos manifest
// with labels from the names and the protocols' splits as tags (src/train/ntu_video_manifest.hpp):
//   oad2d ntu-video-manifest /data/nturgb+d_rgb --out ntu.tsv
//   oad2d eval-videos --manifest ntu.tsv --clips /data/nturgb+d_rgb --out ntu-eval --split test
// Exit codes: 0 ok, 2 bad flags, 3 no NTU video in the folder, 1 I/O failure.
#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "oad2d/core/atomic_file.hpp"
#include "oad2d/train/ntu_video_manifest.hpp"

namespace {

struct NtuVideoManifestArgs {
  std::string folder, out, dataset = "ntu120", protocol = "xsub";
};

void add(CLI::App& app) {
  auto a = std::make_shared<NtuVideoManifestArgs>();
  auto* cmd = app.add_subcommand("ntu-video-manifest", "NTU RGB+D video folder → eval-videos manifest (labels and splits from the names)");
  cmd->add_option("folder", a->folder, "Folder of S###C###P###R###A###_rgb.avi videos")->required();
  cmd->add_option("--out", a->out, "Manifest to write (TSV)")->required();
  cmd->add_option("--dataset", a->dataset, "ntu60 or ntu120")->capture_default_str();
  cmd->add_option("--protocol", a->protocol, "Protocol of the split column: xsub, xview (ntu60) or xset (ntu120)")
      ->capture_default_str();
  cmd->callback([a] {
    namespace ds = oad2d::datasets;
    const auto m = oad2d::train::ntu_video_manifest(a->folder, ds::parse_ntu_dataset(a->dataset),
                                                    ds::parse_ntu_protocol(a->protocol));
    oad2d::write_file_atomic(a->out, m.tsv);
    std::printf("%d videos → %s (%d names not of the dataset, %d actions the detector does not know)\n", m.rows,
                a->out.c_str(), m.skipped_names, m.skipped_actions);
  });
}

}  // namespace

OAD2D_REGISTER_COMMAND(ntu_video_manifest, add)
