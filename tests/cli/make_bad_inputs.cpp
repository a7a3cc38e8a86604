// Writes the viewer's bad-input corpus into a directory: one glTF file per problem the CLI tests
// feed to the tools (each must give a clear message, exit status 2 and write nothing).
#include "gltf_builder.h"

#include <cmath>
#include <cstdio>
#include <fstream>

using penumbra::test::GltfBuilder;

namespace {
bool write(const std::string& path, const std::vector<uint8_t>& bytes) {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    return bool(out);
}
GltfBuilder quadScene() {
    GltfBuilder b;
    b.quad();
    b.node({{"mesh", 0}});
    return b;
}
}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: penumbra_make_bad_inputs DIR\n");
        return 2;
    }
    const std::string dir = argv[1];
    bool ok = true;
    {
        std::vector<uint8_t> bytes = quadScene().glb();
        bytes.resize(bytes.size() / 2);
        ok &= write(dir + "/truncated.glb", bytes);
    }
    {
        const std::string text = "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [{\"primitives\": [";
        ok &= write(dir + "/malformed.gltf", std::vector<uint8_t>(text.begin(), text.end()));
    }
    {
        GltfBuilder b = quadScene();
        b.doc()["accessors"][0]["count"] = 4000;
        ok &= write(dir + "/short_buffer.glb", b.glb());
    }
    {
        GltfBuilder b;
        const int pos = b.floats({0, 0, 0, 1, 0, 0, 1, 1, 0}, "VEC3", 3);
        b.mesh({{"POSITION", pos}}, b.indices({0, 1, 9}));
        b.node({{"mesh", 0}});
        ok &= write(dir + "/index_range.glb", b.glb());
    }
    {
        GltfBuilder b;
        const int pos = b.floats({0, 0, 0, std::nanf(""), 0, 0, 1, 1, 0}, "VEC3", 3);
        b.mesh({{"POSITION", pos}});
        b.node({{"mesh", 0}});
        ok &= write(dir + "/nan.glb", b.glb());
    }
    {
        GltfBuilder b;
        const int pos = b.floats({0, 0, 0, 1, 0, 0, 1, 1, 0}, "VEC3", 3);
        b.mesh({{"POSITION", pos}}, -1, 11);
        b.node({{"mesh", 0}});
        ok &= write(dir + "/bad_mode.glb", b.glb());
    }
    ok &= write(dir + "/good.glb", quadScene().glb());
    {
        // A glTF with its own floor and nothing marked (issue 17): a 6 m floor (the unit quad turned
        // to face +y) under a 1 m box standing 0.5 m above it. The floor is the scene's only planar
        // mesh, so planar shadows must find it.
        GltfBuilder b = quadScene();  // node 0 holds the quad: make it the floor
        auto& floor = b.doc()["nodes"][0];
        floor["rotation"] = {-0.7071067811865476, 0, 0, 0.7071067811865476};  // -90 degrees about x
        floor["scale"] = {6, 6, 6};
        floor["translation"] = {-3, 0, 3};
        b.box();
        b.node({{"mesh", 1}, {"translation", {0, 1.0, 0}}});
        ok &= write(dir + "/own_floor.glb", b.glb());
    }
    {
        // own_floor.glb with its box sliding: a translation animation (LINEAR, 0 to 2 s) from
        // (-1, 1, 0) to (1, 1, 0); penumbra-view plays it over --frames (docs/scenes-and-viewer.md).
        GltfBuilder b = quadScene();
        auto& floor = b.doc()["nodes"][0];
        floor["rotation"] = {-0.7071067811865476, 0, 0, 0.7071067811865476};
        floor["scale"] = {6, 6, 6};
        floor["translation"] = {-3, 0, 3};
        b.box();
        b.node({{"mesh", 1}, {"translation", {-1.0, 1.0, 0}}});
        const int times = b.floats({0.0f, 2.0f}, "SCALAR", 1);
        const int values = b.floats({-1.0f, 1.0f, 0.0f, 1.0f, 1.0f, 0.0f}, "VEC3", 3);
        b.animation({{{"sampler", 0}, {"target", {{"node", 1}, {"path", "translation"}}}}},
                    {{{"input", times}, {"output", values}, {"interpolation", "LINEAR"}}}, "slide");
        ok &= write(dir + "/animated_box.glb", b.glb());
    }
    {
        GltfBuilder b = quadScene();
        const int l = b.light({{"type", "directional"}});
        b.node({{"extensions", {{"KHR_lights_punctual", {{"light", l}}}}}, {"extras", {{"penumbra_casts_shadow", false}}}});
        ok &= write(dir + "/no_shadow_light.glb", b.glb());
    }
    if (!ok) {
        std::fprintf(stderr, "penumbra_make_bad_inputs: cannot write into %s\n", dir.c_str());
        return 1;
    }
    return 0;
}
