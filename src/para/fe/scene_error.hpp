#pragma once
/// A scene that cannot make a StructuralModel: an InputError that also says which membrane
/// element, cable element and node it concerns (-1: none), so that whoever built the scene can add
/// where in its input that is (scene_file.cpp: "membrane element 3 is Gmsh element 17 of group
/// 'canopy'", "model node 4 is Gmsh node tag 5") without reading the message.
#include <string>

#include "para/status.hpp"

namespace para {

class SceneError : public InputError {
 public:
  /// Scene indices (Scene::membranes, Scene::cables, Scene::nodes); -1 where the error has none.
  struct Subject {
    int membrane = -1;
    int cable = -1;
    int node = -1;
  };
  SceneError(const std::string& message, Subject subject) : InputError(message), subject_(subject) {}
  const Subject& subject() const { return subject_; }

 private:
  Subject subject_;
};

}  // namespace para
