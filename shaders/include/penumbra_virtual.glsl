// penumbra_virtual.glsl: shadow lookups into a virtual shadow map (ShadowPass::planVirtual, a
// directional light; penumbra/virtual_shadow.h), for Penumbra's own passes and for a host's.
// Installed with the headers (include/penumbra/glsl/). Positions are camera-relative world space.
//
// Use: declare a PenumbraVirtual (below) inside any uniform buffer and the page table as a
// std430 uint array inside any storage buffer (VirtualShadowOutputs::uniforms and ::table),
// #define PENUMBRA_VIRTUAL_DATA and PENUMBRA_VIRTUAL_TABLE to name them (e.g. `vsm.data`,
// `vsmTable.entries`), include this file again, bind the pool (VirtualShadowOutputs::poolView) with
// a nearest sampler that does not compare (ShadowPass::depthSampler()), and call
// penumbraVirtualShadow(). The first include, before the blocks, declares only the struct.
//
// Addressing. Level l of the clipmap is a window of pagesPerSide^2 pages of pageTexels^2
// texels around the eye: a point's window texel is (its light-space x, y plus the level's
// offset) / the level's texel size. The page table names each window page's physical page in
// the pool (low 24 bits) and the level it is really of (top 8 bits: a coarser page stands in for
// a missing one), or 0xffffffff for none (lit). The pool is a square of poolSide^2 pages whose
// first texel is `pool.xy` of the image bound (its own image: 0, 0; a block of the shadow atlas:
// the block's corner).
#ifndef PENUMBRA_VIRTUAL_TYPES
#define PENUMBRA_VIRTUAL_TYPES
// C++ mirror: penumbra::VirtualShadowUniforms (std140, 384 bytes).
struct PenumbraVirtual {
    mat4 lightFromWorld;  // rotation only: camera-relative world -> light x, y, z
    vec4 levels[16];      // per level: xy offset (m), z 1 / texel (1/m), w texel (m)
    vec4 depth;           // x eye depth 0..1, y 1 / depth range (1/m), z normal offset (texels), w strength
    vec4 select;          // x level 0's reach (m), y pixel angle / texels per pixel, z level 0's texel (m), w levels
    uvec4 dims;           // x pages per side, y texels per page, z pool side (pages), w levels
    uvec4 pool;           // xy the pool's first texel in the image bound, zw 0
};
const uint PENUMBRA_VIRTUAL_NO_PAGE = 0xffffffffu;
#endif

#if defined(PENUMBRA_VIRTUAL_DATA) && defined(PENUMBRA_VIRTUAL_TABLE) && !defined(PENUMBRA_VIRTUAL_GLSL)
#define PENUMBRA_VIRTUAL_GLSL

// The unit vector toward the light (camera-relative world): the light's +z.
vec3 penumbraVirtualToLight() {
    mat4 m = PENUMBRA_VIRTUAL_DATA.lightFromWorld;
    return vec3(m[0][2], m[1][2], m[2][2]);
}

// The level a point reads (VirtualShadowMap::levelOf): the finest whose window holds it and
// whose texels are no smaller than its pixel's footprint.
uint penumbraVirtualLevel(vec3 p) {
    float d = length(p);
    float window = d > PENUMBRA_VIRTUAL_DATA.select.x ? ceil(log2(d / PENUMBRA_VIRTUAL_DATA.select.x)) : 0.0;
    float footprint = d * PENUMBRA_VIRTUAL_DATA.select.y;
    float texel = footprint > PENUMBRA_VIRTUAL_DATA.select.z ? ceil(log2(footprint / PENUMBRA_VIRTUAL_DATA.select.z)) : 0.0;
    return uint(clamp(max(window, texel), 0.0, PENUMBRA_VIRTUAL_DATA.select.w - 1.0));
}

// Light-space x, y (camera-relative) to window texels of level l.
vec2 penumbraVirtualTexel(vec2 lxy, uint l) {
    return (lxy + PENUMBRA_VIRTUAL_DATA.levels[l].xy) * PENUMBRA_VIRTUAL_DATA.levels[l].z;
}

// The page-table index of window page `page` of level l, or -1 outside the window.
int penumbraVirtualEntry(ivec2 page, uint l) {
    int n = int(PENUMBRA_VIRTUAL_DATA.dims.x);
    if (any(lessThan(page, ivec2(0))) || any(greaterThanEqual(page, ivec2(n)))) return -1;
    return (int(l) * n + page.y) * n + page.x;
}

// One depth compare at window texel t of level l, for a receiver at depth z (0..1): 1 lit, 0
// shadowed. A page stood in for by a coarser one is read at the same point's texel there.
float penumbraVirtualTap(sampler2D pool, ivec2 t, uint l, float z) {
    int pt = int(PENUMBRA_VIRTUAL_DATA.dims.y);
    ivec2 page = ivec2(floor(vec2(t) / float(pt)));
    int index = penumbraVirtualEntry(page, l);
    if (index < 0) return 1.0;
    uint e = PENUMBRA_VIRTUAL_TABLE[index];
    if (e == PENUMBRA_VIRTUAL_NO_PAGE) return 1.0;
    uint el = e >> 24, physical = e & 0xffffffu;
    ivec2 local = t - page * pt;
    if (el != l) {
        vec2 lxy = (vec2(t) + 0.5) / PENUMBRA_VIRTUAL_DATA.levels[l].z - PENUMBRA_VIRTUAL_DATA.levels[l].xy;
        ivec2 tc = ivec2(floor(penumbraVirtualTexel(lxy, el)));
        local = tc - ivec2(floor(vec2(tc) / float(pt))) * pt;
    }
    uint side = PENUMBRA_VIRTUAL_DATA.dims.z;
    ivec2 base = ivec2(PENUMBRA_VIRTUAL_DATA.pool.xy) + ivec2(int(physical % side), int(physical / side)) * pt;
    return z <= texelFetch(pool, base + local, 0).r ? 1.0 : 0.0;
}

// Visibility 0..1 toward the light at camera-relative wsPos with unit normal wsN: a 2x2
// bilinear compare, each tap addressed through the page table (so it is exact across page
// edges), at the level the page table holds over the point (its own, or the coarser page
// standing in), the receiver offset along N by depth.z texels of that level, then
// ShadowSettings::strength. 1 outside the light's depth range or where no page stands.
float penumbraVirtualShadow(sampler2D pool, vec3 wsPos, vec3 wsN) {
    uint l = penumbraVirtualLevel(wsPos);
    int pt = int(PENUMBRA_VIRTUAL_DATA.dims.y);
    vec3 lp0 = (PENUMBRA_VIRTUAL_DATA.lightFromWorld * vec4(wsPos, 0.0)).xyz;
    int index = penumbraVirtualEntry(ivec2(floor(penumbraVirtualTexel(lp0.xy, l) / float(pt))), l);
    if (index < 0) return 1.0;
    uint e = PENUMBRA_VIRTUAL_TABLE[index];
    if (e == PENUMBRA_VIRTUAL_NO_PAGE) return 1.0;
    l = e >> 24;
    vec3 p = wsPos + wsN * (PENUMBRA_VIRTUAL_DATA.depth.z * PENUMBRA_VIRTUAL_DATA.levels[l].w);
    vec3 lp = (PENUMBRA_VIRTUAL_DATA.lightFromWorld * vec4(p, 0.0)).xyz;
    float z = PENUMBRA_VIRTUAL_DATA.depth.x - lp.z * PENUMBRA_VIRTUAL_DATA.depth.y;
    if (z < 0.0 || z > 1.0) return 1.0;
    vec2 t = penumbraVirtualTexel(lp.xy, l) - 0.5;
    ivec2 b = ivec2(floor(t));
    vec2 f = t - vec2(b);
    float v00 = penumbraVirtualTap(pool, b, l, z), v10 = penumbraVirtualTap(pool, b + ivec2(1, 0), l, z);
    float v01 = penumbraVirtualTap(pool, b + ivec2(0, 1), l, z), v11 = penumbraVirtualTap(pool, b + ivec2(1, 1), l, z);
    float v = mix(mix(v00, v10, f.x), mix(v01, v11, f.x), f.y);
    return mix(1.0, v, PENUMBRA_VIRTUAL_DATA.depth.w);
}

#endif
