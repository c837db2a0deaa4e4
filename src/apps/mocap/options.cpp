// The mocap app's options table (what `handsight run mocap --help-config` prints).
#include "handsight/apps/mocap/mocap.hpp"

namespace handsight {

namespace {

const OptionSchema<MocapSkinOptions>& skin_schema() {
  using O = MocapSkinOptions;
  static const auto s =
      OptionSchema<O>("mocap.skin")
          .add_choice("centre", &O::centre,
                      {{"seed", MocapCentre::Seed}, {"centroid", MocapCentre::Centroid}, {"palm", MocapCentre::Palm}},
                      "a region's point: min-area rectangle centre (seed), centroid, or distance-transform peak")
          .add("palm_core", &O::palm_core, 0.0, 1.0, "",
               "palm: the core is where the distance transform is at least this share of its peak (0 = the peak)")
          .add("palm_shift", &O::palm_shift, 0.0, 1.0, "",
               "palm: the point moves this share from the core's centre toward the centroid")
          .add("palm_shift_radii", &O::palm_shift_radii, 0.0, 10.0, "radii",
               "palm: ... and this many inscribed radii more (never past the centroid)")
          .add("h_min", &O::h_min, 0, 180, "", "HSV hue low end (OpenCV 0-180; above h_max: wraps through red)")
          .add("h_max", &O::h_max, 0, 180, "", "HSV hue high end")
          .add("s_min", &O::s_min, 0, 255, "", "HSV saturation low end")
          .add("s_max", &O::s_max, 0, 255, "", "HSV saturation high end")
          .add("v_min", &O::v_min, 0, 255, "", "HSV value low end")
          .add("v_max", &O::v_max, 0, 255, "", "HSV value high end")
          .add("median", &O::median, 1, 31, "px", "median filter aperture (odd; 1 = off)")
          .add("regions", &O::regions, 1, 8, "", "largest regions kept (head and two hands)")
          .add("min_area", &O::min_area, 1, 1 << 24, "px", "smaller regions are noise")
          .add("downscale", &O::downscale, 1, 8, "", "segment at 1/downscale of the frame size")
          .add("background", &O::background, "suppress the static background (skin-coloured wood, walls)")
          .add("bg_frames", &O::bg_frames, 1, 100000, "frames", "a pixel steady this long is background")
          .add("bg_steady", &O::bg_steady, 0, 255, "levels", "a steady pixel's colour stays within this")
          .add("bg_diff", &O::bg_diff, 0, 255, "levels", "a skin pixel this close to its background is background")
          .add("bg_guard_radii", &O::bg_guard_radii, 0.0, 20.0, "radii",
               "no background learning within this many palm radii of a moving hand's point")
          .add("bg_guard_reach_mm", &O::bg_guard_reach_mm, 0.0, 1e5, "mm",
               "... a hand measured within this distance of the head")
          .add("bg_guard_still_frames", &O::bg_guard_still_frames, 0, 100000, "frames",
               "... whose point moved within this many frames (0 = no guard)")
          .add("split_far", &O::split_far,
               "a region larger than a hand loses its skin that stereo puts far behind the head (an unlearned backdrop)")
          .add("split_behind_mm", &O::split_behind_mm, 0.0, 1e5, "mm", "depth split: farther than this behind the head")
          .add("split_near_min_mm", &O::split_near_min_mm, 10.0, 1e5, "mm",
               "depth split: disparities searched down to this depth")
          .add("split_block", &O::split_block, 5, 51, "px", "depth split: block size at 1/downscale (odd)");
  return s;
}

const OptionSchema<MocapLabelOptions>& label_schema() {
  using O = MocapLabelOptions;
  static const auto s =
      OptionSchema<O>("mocap.labels")
          .add("cascade", &O::cascade, "Haar cascade file; empty = opencv-data's haarcascade_frontalface_alt2.xml")
          .add("scale_factor", &O::scale_factor, 1.01, 2.0, "", "detectMultiScale scale step")
          .add("min_neighbors", &O::min_neighbors, 0, 50, "", "detectMultiScale neighbours")
          .add("margin", &O::margin, 0.0, 2.0, "", "a region's box grows by this share per side before detection")
          .add("min_face_px", &O::min_face_px, 8, 4096, "px", "smallest face looked for")
          .add("face_skin_min", &O::face_skin_min, 0.0, 1.0, "",
               "a face found in a region's window holds at least this share of skin (0 = not checked)")
          .add("head_jump_px", &O::head_jump_px, 0.0, 1e5, "px", "persistence: the head moves at most this per frame")
          .add("search_every", &O::search_every, 1, 1000, "frames",
               "while the head is followed, the other regions are searched for a face every Nth frame")
          .add("hand_gate_px", &O::hand_gate_px, 0.0, 1e5, "px", "a hand farther from its prediction is a new hand")
          .add("face_y", &O::face_y, 0.0, 1.0, "", "head point: this share of the face box's height below its top")
          .add("side_frames", &O::side_frames, 1, 100000, "frames",
               "both hands this long beyond the head on the wrong image sides: their identities swap")
          .add("hand_max_face_areas", &O::hand_max_face_areas, 0.0, 1e4, "faces",
               "a hand's region holds at most this many face boxes (0 = no limit)")
          .add("arm_piece_gap", &O::arm_piece_gap, 0.0, 10.0, "faces",
               "arm pieces (hand, forearm) this close, in face widths, are one hand region (0 = never)")
          .add("face_track_frames", &O::face_track_frames, 0, 100, "frames",
               "after each detection of the followed face, this many frames follow it by template matching")
          .add("mirror", &O::mirror, "true: the hand on the image's left is the left hand (mirror view)")
          .add("full_frame", &O::full_frame, "run the face detector on the whole frame (the seed's way; slower)");
  return s;
}

const OptionSchema<MocapTrackOptions>& track_schema() {
  using O = MocapTrackOptions;
  static const auto s =
      OptionSchema<O>("mocap.track")
          .add("q", &O::q, 0.0, 1e12, "mm²/s³", "Kalman Q: white-noise acceleration density")
          .add("r", &O::r, 1e-9, 1e9, "mm²", "Kalman R: variance of a triangulated coordinate")
          .add("epipolar_px", &O::epipolar_px, 0.0, 1000.0, "px", "rectified rows of a pair differ at most this")
          .add("refine", &O::refine, "refine each pairing's disparity by patch correlation along the rectified row")
          .add("refine_px", &O::refine_px, 1, 200, "px", "refinement search radius around the regions' disparity")
          .add("refine_skin_only", &O::refine_skin_only, "a hand's refinement patch is compared on its skin pixels only")
          .add("refine_grow_px", &O::refine_grow_px, 0, 10, "px",
               "the refinement's skin pixels grown by this radius (the silhouette's edge)")
          .add("refine_best", &O::refine_best, 0, 64, "",
               "with a prediction, only this many pairings (nearest it) are refined; 0 = all")
          .add("hand_depth_mm", &O::hand_depth_mm, -200.0, 200.0, "mm",
               "a hand's point lies this far behind its visible surface (along the ray)")
          .add("hand_reach_mm", &O::hand_reach_mm, 0.0, 1e5, "mm",
               "a hand farther than this from the head is rejected (0 = no limit)")
          .add("min_depth_mm", &O::min_depth_mm, 0.0, 1e6, "mm", "nearer pairs are mismatches")
          .add("max_depth_mm", &O::max_depth_mm, 0.0, 1e6, "mm", "farther pairs are mismatches")
          .add("max_speed_mm_s", &O::max_speed_mm_s, 0.0, 1e7, "mm/s", "faster jumps are rejected")
          .add("jump_margin_mm", &O::jump_margin_mm, 0.0, 1e6, "mm", "allowance on top of the speed limit")
          .add("lost_frames", &O::lost_frames, 0, 1 << 20, "frames", "unseen this long: the filter restarts")
          .add_choice(
              "filter", &O::filter,
              {{"kalman", MocapFilter::Kalman}, {"one_euro", MocapFilter::OneEuro}, {"none", MocapFilter::None}},
              "output smoothing: Kalman estimate, 1€ filter of the measurements, or raw points")
          .add("euro_min_cutoff_hz", &O::euro_min_cutoff_hz, 1e-3, 1e3, "Hz", "1€ filter: cutoff at rest")
          .add("euro_beta", &O::euro_beta, 0.0, 10.0, "1/mm", "1€ filter: cutoff growth per mm/s of speed");
  return s;
}

const OptionSchema<MocapSkeletonOptions>& skeleton_schema() {
  using O = MocapSkeletonOptions;
  static const auto s =
      OptionSchema<O>("mocap.skeleton")
          .add("calibration_frames", &O::calibration_frames, 0, 100000, "frames",
               "calibration pose frames at the start (arms straight forward); 0 = default body")
          .add("height_mm", &O::height_mm, 500.0, 2500.0, "mm", "body height without a calibration pose")
          .add("head_cone_deg", &O::head_cone_deg, 0.0, 360.0, "°", "look-at cone of the head (seed: 120)")
          .add("elbow_min_deg", &O::elbow_min_deg, 0.0, 180.0, "°", "smallest inner elbow angle")
          .add("elbow_max_deg", &O::elbow_max_deg, 0.0, 180.0, "°", "largest inner elbow angle (180 = straight)")
          .add("elbow_swivel_deg", &O::elbow_swivel_deg, -90.0, 90.0, "°", "elbows swing out this much as hands rise");
  return s;
}

}  // namespace

const OptionSchema<MocapAppOptions>& mocap_app_schema() {
  using O = MocapAppOptions;
  static const auto s = OptionSchema<O>("mocap")
                            .include(&O::skin, skin_schema())
                            .include(&O::labels, label_schema())
                            .include(&O::track, track_schema())
                            .include(&O::skeleton, skeleton_schema())
                            .add("record", &O::record, "BVH file written when the run ends (handsight run --record)")
                            .add("annotate", &O::annotate, "draw the annotated picture");
  return s;
}

}  // namespace handsight
