// The glove's options table: every key with its default, range, unit and meaning (what
// `handsight run glove --help-config` prints and the studio's settings page shows).
#include "handsight/apps/glove/glove.hpp"

namespace handsight {

const OptionSchema<GloveTrackerOptions>& glove_tracker_schema() {
  using O = GloveTrackerOptions;
  constexpr int kBig = 1 << 30;
  constexpr double kHuge = 1e9;
  static const auto schema =
      OptionSchema<O>("glove")
          .add("min_area", &O::min_area, 1, kBig, "px", "blob pixels below which a colour is missing")
          .add("min_colors", &O::min_colors, 2, kBig, "", "fewer visible colours = no glove in view (angles need two)")
          .live()
          .add("background_frames", &O::background_frames, 0, kBig, "frames",
               "frames learned as background at start; static glove-coloured clutter is masked (0 = off)")
          .add("background_scale", &O::background_scale, 1, 8, "",
               "the background model runs on the frame shrunk by this")
          .add("background_late_frames", &O::background_late_frames, 0, kBig, "frames",
               "a glove-coloured cell still this long away from the glove is learned as clutter later (0 = off)")
          .add("background_pan", &O::background_pan,
               "the learned clutter follows the backdrop when the camera pans (shift tracked each frame)")
          .add("white_balance", &O::white_balance,
               "undo the light's colour cast, measured on the glove's white cloth, before the colour tests")
          .add("white_balance_dead_band", &O::white_balance_dead_band, 0.0, 1.0, "log",
               "a cast up to this (|log| per channel) is left to the palette")
          .add("white_balance_rate", &O::white_balance_rate, 0.001, 1.0, "/frame",
               "share of a frame's cloth colour in the smoothed cast")
          .add("white_balance_reset_frames", &O::white_balance_reset_frames, 1, kBig, "frames",
               "frames without a glove after which the cast is forgotten")
          .add("robust_placement", &O::robust_placement, "hand placement fit drops its worst colour")
          .add_choice("select", &O::select, {{"glove", GloveSelect::Glove}, {"largest", GloveSelect::Largest}},
                      "component per colour: ringed by white glove cloth (glove) or the seed's largest")
          .add("rerank", &O::rerank, 0, kBig, "entries", "re-rank the k best by layout (0 or 1 = off)")
          .add("rerank_weight", &O::rerank_weight, 0.0, kHuge, "", "re-rank weight of the Procrustes layout residual")
          .add("rerank_angle_weight", &O::rerank_angle_weight, 0.0, kHuge, "", "re-rank weight of the angle distance")
          .add("rerank_missing", &O::rerank_missing, 0.0, kHuge, "", "re-rank cost per colour seen on one side only")
          .add("rerank_drop", &O::rerank_drop, -kHuge, kHuge, "",
               "re-rank: the residual may leave one colour out at this cost (< 0 = off)")
          .add("rerank_area_spread", &O::rerank_area_spread, 0.0, kHuge, "",
               "re-rank weight of the variance of the patches' log area ratios (0 = off)")
          .add("rerank_shape", &O::rerank_shape, 0.0, kHuge, "",
               "re-rank weight of the patches' shape difference (ellipticity of their pixel covariances; 0 = off)")
          .add("rotation_from_view", &O::rotation_from_view,
               "correct the matched entry's rotation for where the hand is in the view and for the fit's in-plane turn")
          .add("camera_hfov", &O::camera_hfov, 1.0, 179.0, "deg",
               "the camera's horizontal field of view (the viewing rays of rotation_from_view)")
          .add("hold_frames", &O::hold_frames, 0, kBig, "frames",
               "hysteresis: a new pose must win this many frames in a row (0 = off)")
          .live()
          .add("hold_margin", &O::hold_margin, 0.0, kHuge, "", "hysteresis: by this score margin")
          .live()
          .add("outlier_penalty", &O::outlier_penalty, -kHuge, kHuge, "",
               "also match with each colour left out, at this extra cost (< 0 = off)")
          .add("compact", &O::compact, "re-choose each colour near the first choices' median")
          .add("track_weight", &O::track_weight, 0.0, kHuge, "",
               "compact re-choice: bonus for a component near last frame's blob (0 = off)")
          .add("track_radius", &O::track_radius, 1e-3, kHuge, "px", "compact re-choice: radius of that bonus")
          .add("compact_reach_quantile", &O::compact_reach_quantile, 0.0, 1.0, "",
               "compact re-choice: per-colour reach from this quantile of the library's layouts (0 = reach 2)")
          .add("compact_max_distance", &O::compact_max_distance, 0.0, kHuge, "radii",
               "compact re-choice: farther components are not candidates at all (0 = no limit)")
          .add("compact_support", &O::compact_support, 0.0, kHuge, "reaches",
               "compact re-choice: centre on the first choices within this many hand reaches of the best-supported one "
               "(0 = all)")
          .add("compact_hand_limit", &O::compact_hand_limit, 0.0, kHuge, "",
               "compact re-choice: components beyond this many support radii from the centre are out (0 = none)")
          .add("speckle_ratio", &O::speckle_ratio, 0.0, kHuge, "",
               "a component among more than this many times its pixels of same-colour fragments is noise (0 = off)")
          .add("clutter_ring", &O::clutter_ring, 0.0, 1.0, "",
               "a component whose ring is more than this share masked clutter of its colour is clutter (0 = off)")
          .add("ring_area_power", &O::ring_area_power, 0.0, 2.0, "",
               "a component's score is area^this x (0.02 + white-ring fraction)^2 (1 = area counts fully)")
          .add("glove_mask", &O::glove_mask, "keep only components ringed by the glove's white region")
          .add("layout_refine", &O::layout_refine, "re-choose colours where the matched layout puts them")
          .add("layout_sigma", &O::layout_sigma, 1e-3, kHuge, "hand radii",
               "layout refine: Gaussian radius of the prior")
          .add("layout_hypotheses", &O::layout_hypotheses, 1, kBig, "entries",
               "layout refine: the best entry of this many best poses is tried")
          .add("layout_margin", &O::layout_margin, 0.0, kHuge, "", "layout refine: new blobs must score lower by this")
          .add("hand_reach", &O::hand_reach, 0.0, kHuge, "",
               "blobs beyond the placed hand's reach (the library's farthest patch times this) are dropped (0 = off)")
          .add("library_colors_only", &O::library_colors_only, "ignore colours no library entry shows")
          .add("roi_margin", &O::roi_margin, 0, kBig, "px", "the glove's box is grown by this")
          .add("lut_bits", &O::lut_bits, 6, 8, "bits", "colour LUT bits per channel (8 = exact, 16 MiB)")
          .add("mask_min_value", &O::mask_min_value, 0, 255, "", "glove mask: max(B,G,R) of white cloth")
          .add("mask_max_saturation", &O::mask_max_saturation, 1e-6, 1.0, "",
               "glove mask: (max - min) / max of white cloth");
  return schema;
}

const OptionSchema<GloveAppOptions>& glove_app_schema() {
  using O = GloveAppOptions;
  static const auto schema =
      OptionSchema<O>("glove")
          .add("palette", &O::palette, "palette file (handsight calibrate palette)")
          .add("library", &O::library, "pose library file (handsight glove library build|add)")
          .include(&O::tracker, glove_tracker_schema())
          .add("warning_frames", &O::warning_frames, 1, 1 << 30, "frames",
               "a warning state must hold this long before it is reported")
          .live()
          .add("annotate", &O::annotate, "draw the annotated picture")
          .live()
          .add("haptics", &O::haptics, "haptic output: none, wav:DIR, device or device:NAME")
          .add("haptic_port", &O::haptic_port, 0, 65535, "",
               "also take haptic commands on this TCP port of 127.0.0.1 (0 = only on tcp event sinks)");
  return schema;
}

}  // namespace handsight
