// The gestures app's options table (`handsight run gestures --help-config`).
#include "handsight/apps/gestures/gestures.hpp"

namespace handsight {

namespace {
const OptionSchema<HandSegmentOptions>& segment_schema() {
  using O = HandSegmentOptions;
  static const auto s =
      OptionSchema<O>("gestures.segment")
          .add("d_thr_min", &O::d_thr_min, 10, 1000, "mm", "depth band D_min + D_thr: narrowest (seed: 90)")
          .add("d_thr_max", &O::d_thr_max, 10, 1000, "mm", "widest D_thr while COG_D meets COG_rgb (seed: 100)")
          .add("d_thr_step", &O::d_thr_step, 1, 100, "mm", "widening step")
          .add("cog_tol_px", &O::cog_tol_px, 0.0, 1000.0, "px", "COG_D meets COG_rgb within this")
          .add("min_depth", &O::min_depth, 0, 65535, "mm", "nearer readings are noise")
          .add("max_depth", &O::max_depth, 1, 65535, "mm", "farther readings are ignored")
          .add("min_near_pixels", &O::min_near_pixels, 1, 100000, "px", "readings D_min's 10 mm bin needs")
          .add("min_pixels", &O::min_pixels, 1, 1 << 24, "px", "smaller blobs are not hands")
          .add("use_color", &O::use_color, "refine D_thr by COG_rgb; skin colour when depth finds no hand");
  return s;
}
const OptionSchema<SkinHsv>& skin_schema() {
  static const auto s = OptionSchema<SkinHsv>("gestures.skin")
                            .add("skin_h_min", &SkinHsv::h_min, 0.0, 1.0, "", "skin hue from (H/360; seed 0)")
                            .add("skin_h_max", &SkinHsv::h_max, 0.0, 1.0, "", "skin hue to (seed 0.14)")
                            .add("skin_s_min", &SkinHsv::s_min, 0.0, 1.0, "", "skin saturation from (seed 0.2)")
                            .add("skin_s_max", &SkinHsv::s_max, 0.0, 1.0, "", "skin saturation to (seed 0.68)")
                            .add("skin_v_min", &SkinHsv::v_min, 0.0, 1.0, "", "skin value from (seed 0.36)")
                            .add("skin_v_max", &SkinHsv::v_max, 0.0, 1.0, "", "skin value to (seed 1)");
  return s;
}
const OptionSchema<HandSegmentOptions>& segment_all() {
  static const auto s = [] {
    auto x = segment_schema();
    x.include(&HandSegmentOptions::skin, skin_schema());
    return x;
  }();
  return s;
}
}  // namespace

const OptionSchema<GestureOptions>& gestures_schema() {
  using O = GestureOptions;
  static const auto s =
      OptionSchema<O>("gestures")
          .include(&O::segment, segment_all())
          .add("edge_min", &O::edge_min, 1, 255, "grey", "Sobel |Gx|+|Gy| from which a pixel is an edge")
          .add("m_thr_color", &O::lcfc_color_m, 0.001, 1.0, "",
               "LCFC M_thr on colour edges (seed 0.08-0.12 in §3.3.2, 0.07 in §5.1.3)")
          .add("m_thr_depth", &O::lcfc_depth_m, 0.001, 1.0, "", "LCFC M_thr on depth edges (seed 0.05-0.07)")
          .add("md_thr", &O::md_thr, 0.0, 1.0, "", "LCFC Md_thr (seed 0.4-0.5)")
          .add("mask_w", &O::mask_w, 1, 200, "px", "neighbourhood mask width (seed 19)")
          .add("mask_h", &O::mask_h, 1, 200, "px", "neighbourhood mask height (seed 9)")
          .add("min_overlap", &O::min_overlap, 1, 100, "", "clusters in the mask that make a joint (seed: more than 4)")
          .add("min_v", &O::min_v, 0.0, 1.0, "", "clusters darker than this are ignored (seed 0.1)")
          .add("max_joints", &O::max_joints, 1, 100, "", "joint candidates per frame")
          .add("samples", &O::samples, 2, 4096, "", "profile samples N (seed 42)")
          .add("t1", &O::t1, 1e-4, 100.0, "", "profile sampling period (seed 0.5)")
          .add_choice("model", &O::model, {{"shape", GestureModelKind::Shape}, {"seed", GestureModelKind::Seed}},
                      "frame classifier: shape descriptor kNN (default) or the seed's joint cross-correlation vote")
          .add("knn", &O::knn, 1, 50, "", "shape classifier: neighbours that vote")
          .add("model_path", &O::model_path, "the database 'handsight gestures train' wrote")
          .add("grammar", &O::grammar_path, "the grammar YAML (docs/apps/gestures.md)")
          .add("annotate", &O::annotate, "draw the annotated picture");
  return s;
}

GestureOptions finish_options(GestureOptions o) {
  o.lcfc_color.m_thr = o.lcfc_color_m, o.lcfc_depth.m_thr = o.lcfc_depth_m;
  o.lcfc_color.md_thr = o.lcfc_depth.md_thr = o.md_thr;
  o.profile.samples = o.samples, o.profile.t1 = o.t1;
  return o;
}

}  // namespace handsight
