#pragma once
// Pose-library capture (seed §3.4: "the developer holds her hand in front of the camera, and
// presses the capture button") from any source, and from the simulator: tooling behind
// `handsight glove library add|build` and the tests, kept out of the runtime app (which never
// includes sim/).
#include <cstdint>
#include <string>
#include <vector>

#include "handsight/core/source.hpp"
#include "handsight/recognise/pose_library.hpp"
#include "handsight/segment/palette.hpp"

namespace handsight {

/// A palette made from the simulator's painted colours: hue of the paint, hue std 6 deg,
/// saturation/value floors well below the paint (shading, drift).
Palette palette_from_sim_glove();

/// The identifier of what a source shows, averaged over `frames` frames (seed §3.4: "the
/// developer ... holds her hand in front of the camera, and presses the capture button"):
/// per pair the circular mean of the angles seen in at least half of the frames; per colour
/// the mean centroid. Hand centre and scale come from the frames' simulator truth when they
/// carry it, otherwise the centroid mean and 1. Throws InputError when the glove (>= 2
/// colours) is never seen, SourceError when the source fails.
/// `truth_centroids`: take the per-colour centroids from the frames' simulator truth (the
/// rendered patches, i.e. a perfect capture) instead of the colour blobs, and the pixel
/// counts and covariances from the colour blob on each true patch (what the tracker will
/// measure; the patch's own count where no blob is); frames without truth fall back to the
/// blobs.
PoseLibraryEntry capture_library_entry(const Palette& palette, Source& source, const std::string& pose,
                                       cv::Vec3d rotation, int frames, int min_area = 50, bool truth_centroids = false);

struct SimLibraryOptions {
  std::vector<std::string> poses;    ///< empty = the sim:glove stream's poses (glove_default_poses)
  std::vector<cv::Vec3d> rotations;  ///< empty = sim glove_rotation_set()
  uint64_t seed = 1000;              ///< render seed (the eval stream uses others)
  int frames_per_entry = 3;
  int samples = 1;              ///< separate renders (seed -> subject, place) per pose x rotation
  bool truth_centroids = true;  ///< see capture_library_entry
  std::string extra_options;    ///< appended to each sim:glove string ("k=v&k=v")
  bool progress = false;
  int jobs = 1;  ///< renders in parallel (the entries' order and values do not depend on it)
};
/// Renders every pose x rotation with sim:glove and captures one entry each.
PoseLibrary build_sim_library(const Palette& palette, const SimLibraryOptions& opt);

/// The sim:glove source string for one library entry.
std::string sim_glove_entry_source(const std::string& pose, cv::Vec3d rotation, uint64_t seed, int frames,
                                   const std::string& extra_options);

}  // namespace handsight
