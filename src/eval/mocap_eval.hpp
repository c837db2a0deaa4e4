#pragma once
// `handsight eval mocap` and `handsight bench mocap` (seed 001).
#include <nlohmann/json.hpp>

#include "handsight/eval/entries.hpp"

namespace handsight {

/// On sim:mocap (stereo, with truth): the tracker at several distances, scored per frame.
/// Keys: head_error_mm, hand_error_mm ({median, p95}, runs at <= 2 m), label_accuracy,
/// distance_error_ratio, ik_error_mm ({median, p95}), frames, by_distance[...].
/// On a mono video: the full-frame Haar detector against the app's region-limited labels.
/// Keys: frames, frames_with_face, head_labelled_frames, head_label_ratio.
nlohmann::json run_mocap_eval(const RunOptions& opt);

/// ms per 640x480 stereo pair, one thread, per stage; beside the seed's way (reference/:
/// Haar on the full frame) on the same pairs. Keys: ms_per_pair, stages, seed_ms_per_pair.
nlohmann::json bench_mocap(const RunOptions& opt);

}  // namespace handsight
