#pragma once
// The scene factories the registry (registry.cpp) lists: one per file of src/sim/scenes/.
#include <memory>

#include "handsight/sim/scene.hpp"

namespace handsight::sim {

std::unique_ptr<Scene> make_testpattern_scene(const SceneOptions& o);  ///< testpattern.cpp
std::unique_ptr<Scene> make_glove_scene(const SceneOptions& o);        ///< glove.cpp
std::unique_ptr<Scene> make_skin_scene(const SceneOptions& o);         ///< skin.cpp
std::unique_ptr<Scene> make_chessboard_scene(const SceneOptions& o);   ///< chessboard.cpp
std::unique_ptr<Scene> make_mocap_scene(const SceneOptions& o);        ///< mocap.cpp
std::unique_ptr<Scene> make_desk_scene(const SceneOptions& o);         ///< desk.cpp
std::unique_ptr<Scene> make_board_scene(const SceneOptions& o);        ///< board.cpp
std::unique_ptr<Scene> make_depth_scene(const SceneOptions& o);        ///< depth.cpp

}  // namespace handsight::sim
