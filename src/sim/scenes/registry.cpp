// The one list of simulator scenes (one file per scene beside this one) and the per-frame seed.
#include "../engine/random.hpp"
#include "factories.hpp"
#include "handsight/core/error.hpp"

namespace handsight::sim {

const std::vector<SceneInfo>& scenes() {
  static const std::vector<SceneInfo> list = {
      {"testpattern", "a moving white disc over a gradient (truth: its centre)", make_testpattern_scene},
      {"glove",
       "white glove with coloured patches posing over clutter (pose=NAME rotation=rx,ry,rz poses=a,b rotations=default "
       "clutter=0|1 drift=0|1 noise=0|1 blur=0|1 jpeg=Q palette=FILE subject=N side=right|left hold=8 transition=4; "
       "truth: pose, rotation, keypoints, patches)",
       make_glove_scene},
      {"skin",
       "one or two bare hands (skin tones, subjects) over photos with wood/skin distractors (pose=NAME poses=a,b "
       "hands=1|2 tone=0..5 subject=N clutter drift noise blur jpeg segment=150; truth: hands[] keypoints, bbox, "
       "pixels)",
       make_skin_scene},
      {"chessboard",
       "calibration chessboard at random poses through a distorting camera (board=9x6 square=25 stereo=0|1 hold=1 "
       "noise=2; truth: pose, corners)",
       make_chessboard_scene},
      {"mocap",
       "a person (real face, two bare hands) in front of a stereo rig (baseline=90 face=0|1 skin=0..5 backdrop=PHOTO "
       "noise=2.5 jpeg=0 blur=1; truth: head, hands 2-D/3-D)",
       make_mocap_scene},
      {"desk",
       "a stereo rig with slight toe-in over a bright desk screen; a hand points, hovers and taps (circles=1 "
       "circle_frames=10 hand=0|1 baseline=120 screen_width=1024 screen_height=768 skin=0..5 targets=X,Y;X,Y;... "
       "hold_frames=N hold_height_mm=3.5 drags=0|1 content=windows|plain; truth: screen plane, fingertip, touch, "
       "target, circle)",
       make_desk_scene},
      {"board",
       "a projector picture on a wall with a hand moving and clicking over it (variant=mono|stereo|ir baseline=120 "
       "skin=0..5 mask=0|1; truth: picture corners, gesture, fingertip, screen point, touch, LED, skin runs with mask=1)",
       make_board_scene},
      {"depth",
       "Kinect-like 640x480 depth (mm, quantised, holes, noise) + registered colour of a person making 10 gestures "
       "(subject=0..9 gesture=0..9 variation=0..9, default: all cycle; depth_noise=0.05; truth: hand keypoints, "
       "fingertips, nearest depth)",
       make_depth_scene},
  };
  return list;
}

const SceneInfo& find_scene(const std::string& name) {
  std::string known;
  for (const auto& s : scenes()) {
    if (s.name == name) return s;
    known += (known.empty() ? "" : ", ") + s.name;
  }
  throw InputError("sim: unknown scene '" + name + "' (known: " + known + ")");
}

uint64_t frame_seed(uint64_t seed, int64_t index) {
  // splitmix64 of (seed, index): independent, well-mixed streams per frame.
  return rnd::mix64(seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(index) + 0x632BE59BD9B4E019ull);
}

}  // namespace handsight::sim
