// The label stage's hand rules (see hands.hpp).
#include "hands.hpp"

#include <algorithm>
#include <cmath>

namespace handsight::mocap {

namespace {

cv::Point2d face_centre(const cv::Rect& f) { return {f.x + f.width / 2.0, f.y + f.height / 2.0}; }

bool holds(const cv::Rect& box, const cv::Point2d& p) { return box.contains(cv::Point(cvRound(p.x), cvRound(p.y))); }

bool too_large(double area, const cv::Rect& face, const HandRules& rules) {
  return rules.max_face_areas > 0 && area > rules.max_face_areas * face.area();
}

/// A known hand is predicted inside `box` (a hand in front of the face, or merged with the
/// head's region beside it).
bool hand_inside(const cv::Rect& box, const std::array<cv::Point2d, 2>& predicted, const std::array<bool, 2>& known) {
  for (int h = 0; h < 2; ++h)
    if (known[static_cast<size_t>(h)] && holds(box, predicted[static_cast<size_t>(h)])) return true;
  return false;
}

/// The region nearest each known hand's prediction (-1 when unknown).
std::array<int, 2> nearest_to_hands(const std::vector<MocapRegion>& regions, int head,
                                    const std::array<cv::Point2d, 2>& predicted, const std::array<bool, 2>& known) {
  std::array<int, 2> out{-1, -1};
  for (int h = 0; h < 2; ++h) {
    if (!known[static_cast<size_t>(h)]) continue;
    double bd = 1e300;
    for (int i = 0; i < static_cast<int>(regions.size()); ++i) {
      if (i == head) continue;
      const double d = cv::norm(regions[static_cast<size_t>(i)].centre - predicted[static_cast<size_t>(h)]);
      if (d < bd) bd = d, out[static_cast<size_t>(h)] = i;
    }
  }
  return out;
}

}  // namespace

int box_gap(const cv::Rect& a, const cv::Rect& b) {
  const int gx = std::max({0, a.x - (b.x + b.width), b.x - (a.x + a.width)});
  const int gy = std::max({0, a.y - (b.y + b.height), b.y - (a.y + a.height)});
  return std::max(gx, gy);
}

int merge_arm_pieces(std::vector<MocapRegion>& regions, int head, const cv::Rect& face, const HandRules& rules,
                     const std::array<cv::Point2d, 2>& predicted, const std::array<bool, 2>& known) {
  if (rules.piece_gap <= 0 || face.area() <= 0) return head;
  const double gap = rules.piece_gap * face.width;
  const cv::Point2d fc = face_centre(face);
  for (bool merged = true; merged;) {
    merged = false;
    const std::array<int, 2> owner = nearest_to_hands(regions, head, predicted, known);
    const int n = static_cast<int>(regions.size());
    for (int i = 0; i < n && !merged; ++i) {
      for (int j = i + 1; j < n && !merged; ++j) {
        if (i == head || j == head) continue;
        MocapRegion& a = regions[static_cast<size_t>(i)];
        const MocapRegion& b = regions[static_cast<size_t>(j)];
        if (box_gap(a.box, b.box) > gap) continue;
        if (holds(a.box, fc) || holds(b.box, fc)) continue;
        if (too_large(a.area + b.area, face, rules)) continue;
        // Each the nearest region of a different hand: two hands side by side, not one arm.
        if (owner[0] >= 0 && owner[1] >= 0 && owner[0] != owner[1] &&
            ((owner[0] == i && owner[1] == j) || (owner[0] == j && owner[1] == i)))
          continue;
        // The hand's piece is the widest (the palm is wider than the forearm; measured on
        // sim:mocap seeds 1 and 4 against the piece farther from the shoulder, the upper piece
        // and the larger one: hands 25.8 / 51.0 mm, against 27.7 / 62.1, 25.8 / 54.3, 25.8 / 51.0).
        const bool pick_b = b.radius > a.radius;
        MocapRegion m = pick_b ? b : a;
        m.box = a.box | b.box;
        m.area = a.area + b.area;
        a = m;
        regions.erase(regions.begin() + j);
        if (head > j) --head;
        merged = true;
      }
    }
  }
  // Largest first again (an insertion sort in place: a few regions; the head's index follows).
  for (size_t k = 1; k < regions.size(); ++k)
    for (size_t m = k; m > 0 && regions[m].area > regions[m - 1].area; --m) {
      std::swap(regions[m], regions[m - 1]);
      if (head == static_cast<int>(m)) head = static_cast<int>(m - 1);
      else if (head == static_cast<int>(m - 1)) head = static_cast<int>(m);
    }
  return head;
}

void hand_candidates(const std::vector<MocapRegion>& regions, int head, const cv::Rect& face, const HandRules& rules,
                     const std::array<cv::Point2d, 2>& predicted, const std::array<bool, 2>& known,
                     std::vector<int>& out) {
  out.clear();
  const bool have_face = face.area() > 0;
  for (int i = 0; i < static_cast<int>(regions.size()); ++i) {
    if (i == head) continue;
    const MocapRegion& r = regions[static_cast<size_t>(i)];
    if (have_face && too_large(r.area, face, rules)) continue;
    // Holding the face's centre: the head's skin merged with the backdrop, unless a hand is
    // predicted inside it (a hand that touched the head). (Without that exception seed 6's
    // labels fell 0.974 -> 0.853.)
    if (have_face && holds(r.box, face_centre(face)) && !hand_inside(r.box, predicted, known)) continue;
    out.push_back(i);
  }
}

}  // namespace handsight::mocap
