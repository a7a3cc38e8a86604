// penumbra/planar_receivers.h: finding planar-shadow receivers in a scene that marks none
// (docs/planar-shadows.md, "Receivers without marking").
//
// Planar shadows flatten casters onto receiver planes, so they need to know the receivers. A
// scene can mark them (MeshInstance::receiver, the glTF node extra penumbra_receiver, the tools'
// --ground). A glTF file with its own floor marks nothing; findPlanarReceivers() looks for the
// instances a user would call its floor or walls: a mesh whose every vertex lies on one plane, on
// whose one side the casters stand, and whose outline in that plane covers most of the casters'
// footprint there. The renderer never guesses on its own: a host calls this (or
// markPlanarReceivers) before ForwardRenderer::upload, and can show what was chosen.
//
// Ownership: plain values; the scene is only read (or, by markPlanarReceivers, its instances'
// receiver flags written). Threads: any, on a scene no other thread writes. Failure: none; a scene
// with no such mesh gives an empty list, with a reason per rejected planar mesh.
#pragma once

#include <penumbra/scene.h>

#include <glm/glm.hpp>

#include <string>
#include <vector>

namespace penumbra {

struct PlanarReceiverOptions {
    // Flat: every vertex within flatness x the mesh's world-space diagonal of its plane.
    double flatness = 1e-4;
    // Large enough: its rectangle in the plane covers at least this fraction of the rectangle the
    // casters' world bounds project to on the plane (orthogonally).
    double coverage = 0.5;
    // On one side: no corner of the casters' bounds further than this fraction of their diagonal
    // behind the plane (objects resting on a floor touch it).
    double behind = 0.01;
};

struct PlanarReceiverCandidate {
    uint32_t instance = 0;
    glm::dvec3 normal{0.0};  // unit, toward the casters
    double offset = 0;       // the plane: dot(normal, x) + offset = 0
    double coverage = 0;     // fraction of the casters' rectangle its rectangle covers
    bool chosen = false;
    std::string reason;      // why it was chosen or not, one line
};

struct PlanarReceiverSearch {
    std::vector<PlanarReceiverCandidate> planar;  // every planar instance, in instance order
    std::vector<uint32_t> chosen;                 // the receivers, in instance order
    size_t casters = 0;                           // non-planar shadow casters the search stood them against
};

// Every instance whose mesh is planar, judged as a receiver. Casters are the shadow-casting
// instances whose mesh is not planar (all other casting instances when every mesh is planar).
PlanarReceiverSearch findPlanarReceivers(const Scene& scene, const PlanarReceiverOptions& options = {});

// When no instance is a receiver yet, marks the chosen ones (MeshInstance::receiver) and returns
// the search; when the scene marks receivers itself, changes nothing and returns an empty search.
PlanarReceiverSearch markPlanarReceivers(Scene& scene, const PlanarReceiverOptions& options = {});

}  // namespace penumbra
