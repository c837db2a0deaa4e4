#pragma once
// Which skin regions of the left view can be a hand, once the head is known (the label stage's
// hand rules). A hand is measured against the face: its region is at most `max_face_areas`
// face boxes (a skin-coloured backdrop the background model has not learned yet, or a hand
// merged with it, is larger), it does not hold the face's centre (the head's skin merged with
// the backdrop beside it) unless a hand is predicted inside it, and the pieces of one arm that the wrist's shading or the median
// filter split (hand and forearm) are one region whose point is the hand's piece.
#include <array>
#include <vector>

#include <opencv2/core.hpp>

#include "handsight/apps/mocap/mocap.hpp"

namespace handsight::mocap {

struct HandRules {
  double max_face_areas = 6;  ///< a hand region holds at most this many face boxes (0 = no limit)
  double piece_gap = 0.25;    ///< arm pieces this close (face widths, box to box) are one region (0 = never)
};

/// Gap between two boxes: the larger of the horizontal and vertical gaps (0 when they touch
/// or overlap).
int box_gap(const cv::Rect& a, const cv::Rect& b);

/// Merges pieces of one arm among the regions other than `head` (which may be -1): two pieces
/// whose boxes are within `piece_gap` face widths, neither holding the face's centre, whose
/// areas together stay under the hand limit, and which are not each the nearest region of a
/// different known hand (`predicted`, `known`: the hands' predicted image positions). The
/// merged region keeps the box of both, their area, and the point and shape of the widest
/// piece (the larger inscribed radius: the palm is wider than the forearm; the larger piece
/// when the radii are equal).
/// Regions stay largest first. Returns the head's index after the merges.
int merge_arm_pieces(std::vector<MocapRegion>& regions, int head, const cv::Rect& face, const HandRules& rules,
                     const std::array<cv::Point2d, 2>& predicted, const std::array<bool, 2>& known);

/// The regions that can be a hand (not `head`), largest first, into `out`: not larger than the
/// limit, not holding the face's centre unless a known hand is predicted inside the region.
void hand_candidates(const std::vector<MocapRegion>& regions, int head, const cv::Rect& face, const HandRules& rules,
                     const std::array<cv::Point2d, 2>& predicted, const std::array<bool, 2>& known,
                     std::vector<int>& out);

}  // namespace handsight::mocap
