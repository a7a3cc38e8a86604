// findPlanarReceivers against scenes built here, whose floors, walls and decals are placed by
// hand: which instances are planar, the plane each lies in (normal and offset from the placing
// transform, in double), the coverage of the casters' footprint (rectangle areas by hand), and
// the reasons a planar mesh is refused.
#include <penumbra/planar_receivers.h>

#include <glm/gtc/matrix_transform.hpp>

#include <gtest/gtest.h>

using namespace penumbra;

namespace {

uint32_t add(Scene& s, Mesh m, const glm::dmat4& world) {
    s.meshes.push_back(std::move(m));
    if (s.materials.empty()) s.materials.push_back(Material{});
    MeshInstance inst;
    inst.mesh = uint32_t(s.meshes.size() - 1);
    inst.worldFromObject = world;
    s.instances.push_back(inst);
    return uint32_t(s.instances.size() - 1);
}

glm::dmat4 at(glm::dvec3 t, glm::dvec3 scale = glm::dvec3(1.0)) { return glm::scale(glm::translate(glm::dmat4(1.0), t), scale); }

const PlanarReceiverCandidate* find(const PlanarReceiverSearch& s, uint32_t instance) {
    for (const auto& c : s.planar)
        if (c.instance == instance) return &c;
    return nullptr;
}

}  // namespace

// A 10 m floor at y = 0 under two boxes, a 10 cm decal on top of one box, and a box far off to
// the side (so the casters' footprint is known): the floor is chosen with normal +y, offset 0;
// the decal is refused, its rectangle covering a tiny part of the footprint; the boxes are not
// planar.
TEST(PlanarReceivers, AFloorUnderItsCastersIsChosenAndADecalIsNot) {
    Scene s;
    const uint32_t floor = add(s, makePlane(1.0f), at({0, 0, 0}, {5, 1, 5}));
    const uint32_t a = add(s, makeBox({0.5f, 0.5f, 0.5f}), at({-1, 0.5, 0}));
    const uint32_t b = add(s, makeBox({0.5f, 1.0f, 0.5f}), at({2, 1.0, 1}));
    const uint32_t decal = add(s, makePlane(0.05f), at({-1, 1.0, 0}));
    const PlanarReceiverSearch r = findPlanarReceivers(s);
    EXPECT_EQ(r.casters, 2u);
    ASSERT_EQ(r.planar.size(), 2u);
    EXPECT_EQ(find(r, a), nullptr);
    EXPECT_EQ(find(r, b), nullptr);
    const auto* f = find(r, floor);
    ASSERT_NE(f, nullptr);
    EXPECT_TRUE(f->chosen) << f->reason;
    EXPECT_NEAR(f->normal.y, 1.0, 1e-12);
    EXPECT_NEAR(f->offset, 0.0, 1e-12);
    // Casters' bounds x [-1.5, 2.5], z [-0.5, 1.5]: all inside the floor's [-5, 5]^2.
    EXPECT_NEAR(f->coverage, 1.0, 1e-12);
    const auto* d = find(r, decal);
    ASSERT_NE(d, nullptr);
    EXPECT_FALSE(d->chosen);
    // The decal (0.1 m square) sits on box a's top at y = 1, inside the casters' bounds
    // (y up to 2): casters on both sides of it.
    EXPECT_NE(d->reason.find("both sides"), std::string::npos) << d->reason;
    EXPECT_EQ(r.chosen, std::vector<uint32_t>{floor});
}

// A tilted floor far from the origin (rotated 20 degrees about z, moved 1e5 m), and a wall: the
// plane found is the placing transform's, the normal turned toward the casters even when the
// mesh's winding faces away.
TEST(PlanarReceivers, TiltedFarFloorAndAWallFacingAwayGetTheirPlanes) {
    Scene s;
    const glm::dvec3 far(1e5, -2e4, 3e4);
    const glm::dmat4 tilt = glm::rotate(glm::translate(glm::dmat4(1.0), far), glm::radians(20.0), glm::dvec3(0, 0, 1));
    const uint32_t floor = add(s, makePlane(1.0f), glm::scale(tilt, glm::dvec3(8, 1, 8)));
    // The casters: a box resting 1 m above the floor's centre, along the floor's normal.
    const glm::dvec3 n = glm::dvec3(tilt * glm::dvec4(0, 1, 0, 0));
    add(s, makeBox({0.5f, 0.5f, 0.5f}), tilt * at({0, 1.0, 0}));
    // A wall at x = 4 in the floor's frame, its mesh's normal (+y of the plane) turned to +x: away
    // from the box.
    const glm::dmat4 wall = tilt * glm::rotate(at({4, 2, 0}), glm::radians(-90.0), glm::dvec3(0, 0, 1)) * glm::scale(glm::dmat4(1.0), glm::dvec3(2, 1, 8));
    const uint32_t w = add(s, makePlane(1.0f), wall);
    const PlanarReceiverSearch r = findPlanarReceivers(s);
    const auto* f = find(r, floor);
    ASSERT_NE(f, nullptr);
    EXPECT_TRUE(f->chosen) << f->reason;
    EXPECT_NEAR(glm::dot(f->normal, n), 1.0, 1e-9);
    EXPECT_NEAR(glm::dot(f->normal, far) + f->offset, 0.0, 1e-6);
    const auto* wl = find(r, w);
    ASSERT_NE(wl, nullptr);
    const glm::dvec3 wallOut = glm::dvec3(tilt * glm::dvec4(1, 0, 0, 0));  // the mesh's own facing
    EXPECT_NEAR(glm::dot(wl->normal, -wallOut), 1.0, 1e-9) << "the normal must face the casters";
    // The box's footprint on the wall plane is its 1 m square side, inside the wall's 4 x 16 m.
    EXPECT_TRUE(wl->chosen) << wl->reason;
}

// A floor too small for its casters' footprint, and a floor with one vertex lifted by twice the
// flatness tolerance (not planar): refused, with the figure that refused them.
TEST(PlanarReceivers, SmallOrBentFloorsAreRefusedWithTheirFigures) {
    Scene casters;
    // Casters' bounds: x [-2, 2], z [-2, 2] (two boxes at the corners): 16 m^2.
    add(casters, makeBox({0.5f, 0.5f, 0.5f}), at({-1.5, 0.5, -1.5}));
    add(casters, makeBox({0.5f, 0.5f, 0.5f}), at({1.5, 0.5, 1.5}));
    // A 2 x 2 m floor centred: covers 4 of 16 m^2 = 25%.
    Scene s = casters;
    const uint32_t small = add(s, makePlane(1.0f), at({0, 0, 0}));
    const PlanarReceiverSearch r = findPlanarReceivers(s);
    const auto* sm = find(r, small);
    ASSERT_NE(sm, nullptr);
    EXPECT_FALSE(sm->chosen);
    EXPECT_NEAR(sm->coverage, 0.25, 1e-12);
    EXPECT_NE(sm->reason.find("covers 25%"), std::string::npos) << sm->reason;
    EXPECT_TRUE(r.chosen.empty());
    // A 10 x 10 m floor with one vertex lifted by twice the flatness tolerance (1e-4 of its
    // diagonal, 10 sqrt 2 m) is not planar, so it is a caster, not a candidate; lifted by half
    // the tolerance it is planar and chosen.
    for (const double k : {2.0, 0.5}) {
        Scene t = casters;
        Mesh bent = makePlane(1.0f);
        bent.positions[2].y = float(k * 1e-4 * std::sqrt(200.0) / 5.0);
        const uint32_t b = add(t, bent, at({0, -0.01, 0}, {5, 5, 5}));
        const PlanarReceiverSearch found = findPlanarReceivers(t);
        if (k > 1) {
            EXPECT_EQ(find(found, b), nullptr) << "a vertex 2x the flatness tolerance off the plane is not planar";
            EXPECT_EQ(found.casters, 3u);
        } else {
            const auto* ok = find(found, b);
            ASSERT_NE(ok, nullptr);
            EXPECT_TRUE(ok->chosen) << ok->reason;
        }
    }
}

// markPlanarReceivers marks what it finds, and changes nothing in a scene that marks its own.
TEST(PlanarReceivers, MarkingLeavesAScenesOwnReceiversAlone) {
    Scene s;
    const uint32_t floor = add(s, makePlane(1.0f), at({0, 0, 0}, {5, 1, 5}));
    add(s, makeBox({0.5f, 0.5f, 0.5f}), at({0, 0.5, 0}));
    const uint32_t other = add(s, makePlane(1.0f), at({0, -1, 0}, {6, 1, 6}));
    Scene marked = s;
    const PlanarReceiverSearch found = markPlanarReceivers(s);
    EXPECT_EQ(found.chosen, (std::vector<uint32_t>{floor, other}));
    EXPECT_TRUE(s.instances[floor].receiver && s.instances[other].receiver);
    marked.instances[other].receiver = true;
    const PlanarReceiverSearch none = markPlanarReceivers(marked);
    EXPECT_TRUE(none.planar.empty());
    EXPECT_FALSE(marked.instances[floor].receiver) << "a scene's own choice is kept";
}
