// The desk's options table (what `handsight run desk --help-config` prints).
#include "handsight/apps/desk/desk.hpp"

namespace handsight {

namespace {

const OptionSchema<DeskBlobOptions>& blob_schema() {
  using O = DeskBlobOptions;
  static const auto s =
      OptionSchema<O>("desk.blob")
          .add_choice("luminance", &O::luminance,
                      {{"otsu", DeskLuminance::Otsu}, {"mask", DeskLuminance::Mask}, {"fixed", DeskLuminance::Fixed}},
                      "hand pixels: Otsu threshold of the screen area, the seed's bit mask, or a fixed threshold")
          .add("mask", &O::mask, 1, 255, "", "hand = (grey AND mask) == 0; 240 = 11110000 (seed 003), 128 = grey < 128")
          .add("threshold", &O::threshold, 0, 256, "grey", "luminance=fixed: hand when grey < this")
          .add("otsu_min", &O::otsu_min, 0, 256, "grey", "luminance=otsu: lowest threshold used")
          .add("otsu_max", &O::otsu_max, 0, 256, "grey", "luminance=otsu: highest threshold used")
          .add("background", &O::background,
               "a hand pixel must also differ in colour from the learnt screen picture (seed 003 §6.2)")
          .add("background_contrast", &O::background_contrast, 0, 765, "grey",
               "sum of |B|+|G|+|R| differences from the picture")
          .add("background_rate", &O::background_rate, 0.0, 1.0, "/frame", "picture update rate outside the hand")
          .add("background_rate_hand", &O::background_rate_hand, 0.0, 1.0, "/frame",
               "picture update rate under the hand")
          .add("background_guard_px", &O::background_guard_px, 0, 100, "px",
               "the hand mask is dilated by this before updating")
          .add("background_every", &O::background_every, 1, 1000, "frames",
               "the picture is updated every this many frames")
          .add("background_islands", &O::background_islands,
               "the picture under blobs not entering from the screen's edge is learnt at background_rate")
          .add("background_warmup_frames", &O::background_warmup_frames, 0, 100000, "frames",
               "0: the first frame is the picture; N: its dark pixels are learnt within N frames")
          .add("skin", &O::skin,
               "skin model file: no picture learning under the hand where the pixel is skin (empty = off)")
          .add("close_px", &O::close_px, 0, 10, "px",
               "closing radius, within the luminance mask, that joins a finger cut by picture parts of its colour")
          .add("open_px", &O::open_px, 0, 10, "px", "opening radius that removes thin dark lines of the picture")
          .add("border_px", &O::border_px, 0, 50, "px", "the calibrated screen area is shrunk by this")
          .add("predicted_window", &O::predicted_window, "threshold only around each fingertip's Kalman prediction")
          .add("window_px", &O::window_px, 16, 4096, "px", "side of the predicted window");
  return s;
}

const OptionSchema<DeskFingertipOptions>& fingertip_schema() {
  using O = DeskFingertipOptions;
  static const auto s =
      OptionSchema<O>("desk.fingertip")
          .add_choice("pick", &O::pick, {{"farthest", DeskTipPick::Farthest}, {"norm", DeskTipPick::Norm}},
                      "among DCV candidates: farthest from the arm's entry, or the seed's smallest norm")
          .add("refine_codes", &O::refine_codes, 0, 100, "codes",
               "tip = mean of the contour points this close (0 = off)")
          .add("end_fit", &O::end_fit, "tip = sub-pixel end of the outline along the finger's midline")
          .add("s", &O::dcv_s, 1, 1000, "codes", "DCV half window (2s+1 codes; seed: 40)")
          .add("max_component", &O::dcv_max_component, 0, 10000, "", "accept |v_j| <= this (seed: 12)")
          .add("max_norm", &O::dcv_max_norm, 0, 40000, "", "accept sum |v_j| <= this (seed: 30)")
          .add("min_area", &O::min_area, 1, 1 << 30, "px", "smaller blobs are not hands")
          .add("require_edge", &O::require_edge, "a hand blob must enter the screen area from its edge")
          .add("max_tips", &O::max_tips, 1, 64, "", "fingertips per view (largest blobs first)");
  return s;
}

const OptionSchema<DeskTrackOptions>& track_schema() {
  using O = DeskTrackOptions;
  static const auto s =
      OptionSchema<O>("desk.track")
          .add("q", &O::q, 0.0, 1e12, "mm²/s³", "Kalman Q: white-noise acceleration density")
          .add("r", &O::r, 1e-9, 1e9, "mm²", "Kalman R: variance of a triangulated coordinate")
          .add("max_ray_gap_mm", &O::max_ray_gap_mm, 0.0, 1e6, "mm",
               "left/right tips whose rays miss by more are not paired")
          .add("match_radius_mm", &O::match_radius_mm, 0.0, 1e6, "mm",
               "farther from every prediction = a new fingertip")
          .add("lost_frames", &O::lost_frames, 0, 1 << 30, "frames", "a fingertip unseen this long ends")
          .add("min_height_mm", &O::min_height_mm, -1e6, 1e6, "mm",
               "pairs triangulated lower below the plane are mismatches")
          .add("max_height_mm", &O::max_height_mm, -1e6, 1e6, "mm",
               "pairs triangulated higher above the plane are mismatches")
          .add("cap_model", &O::cap_model,
               "move the triangulated outline end to the apex of the finger's round end (needs end_fit)")
          .add("cap_pitch_deg", &O::cap_pitch_deg, -90.0, 90.0, "deg",
               "cap_model: the finger's pitch down towards the screen");
  return s;
}

const OptionSchema<DeskTouchOptions>& touch_schema() {
  using O = DeskTouchOptions;
  static const auto s =
      OptionSchema<O>("desk.touch")
          .add("press_mm", &O::press_mm, -1e6, 1e6, "mm", "touch_down below this plane distance (seed: 40)")
          .add("release_mm", &O::release_mm, -1e6, 1e6, "mm", "touch_up above this plane distance")
          .add("move_px", &O::move_px, 0.0, 1e6, "px", "touch_move when the screen point moved this far")
          .add("min_hits", &O::min_hits, 1, 1000, "frames",
               "a fingertip presses/releases only when measured, after this many measured frames")
          .add("require_hover", &O::require_hover,
               "a fingertip presses only after a descent of descent_mm (a tap comes from above)")
          .add("descent_mm", &O::descent_mm, 0.0, 1e6, "mm",
               "require_hover: this far below the highest point its track was measured at")
          .add("descent_carry_frames", &O::descent_carry_frames, 0, 100000, "frames",
               "a track born this soon after another ended near it carries on its descent")
          .add("descent_carry_px", &O::descent_carry_px, 0.0, 1e6, "px",
               "... and this close to that track's last screen point")
          .add("grace_frames", &O::grace_frames, 0, 1000, "frames",
               "a lost touching fingertip holds its touch this long for a new track to continue it")
          .add("rejoin_px", &O::rejoin_px, 0.0, 1e6, "px",
               "a new track this close to a held touch's last screen point continues it");
  return s;
}

}  // namespace

const OptionSchema<DeskAppOptions>& desk_app_schema() {
  using O = DeskAppOptions;
  static const auto s =
      OptionSchema<O>("desk")
          .add("screen", &O::screen,
               "screen calibration file (handsight calibrate screen) when --calibration is the rig")
          .add("graph", &O::graph, "graph drawing: the graph's JSON file (run desk --graph FILE)")
          .add("graph_out", &O::graph_out, "the final layout (default: beside the graph, NAME.layout.json)")
          .add("graph_unit_px", &O::graph_unit_px, 10.0, 2000.0, "px", "Eades' natural spring length")
          .add("graph_grab_px", &O::graph_grab_px, 1.0, 500.0, "px", "a touch this close to a node grabs it")
          .add("graph_drag_px", &O::graph_drag_px, 0.0, 500.0, "px",
               "a grabbed node moves once its touch has moved this far (a tap leaves it in place)")
          .add("graph_steps", &O::graph_steps, 0, 100, "", "spring-embedder steps per frame (the layout settles)")
          .add("graph_events", &O::graph_events,
               "emit the graph's layout each frame (status event 'graph'; the studio)")
          .include(&O::blob, blob_schema())
          .include(&O::fingertip, fingertip_schema())
          .include(&O::track, track_schema())
          .include(&O::touch, touch_schema())
          .add("annotate", &O::annotate, "draw the annotated picture");
  return s;
}

}  // namespace handsight
