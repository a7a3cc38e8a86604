// penumbra_shadow.glsl: shadow-map lookups and filters, for Penumbra's main pass and for a host's.
// Installed with the headers (include/penumbra/glsl/). Positions are camera-relative world space
// (world minus the camera position).
//
// Use: include penumbra_shadow_types.glsl, declare a PenumbraShadow member in any uniform block
// (filled from penumbra::ShadowUniforms), #define PENUMBRA_SHADOW_DATA to that member (e.g.
// `host.shadow`), include this file, bind the map twice at bindings of your choosing (a comparison
// sampler and a plain nearest sampler on the same view), and call penumbraShadow2D() (directional
// cascades, spot) or penumbraShadowCube() (point). Both return visibility 0..1 toward the light.
// ShadowFilter::Moments: the 2D functions' overloads that take a third sampler read the map's
// moments (ShadowLightOutputs::moments, a linear sampler: ShadowPass::momentSampler()); without
// it, and for cube maps, a Moments light is read with the 2x2 compare.
// Nothing here reads Penumbra's frame block: only the PenumbraShadow you name and the samplers
// you pass. Light direction and attenuation for a host's own light block: penumbra_lights.glsl.
// The block is read in place through the macro, never copied into a function argument: a copied
// struct with dynamically indexed arrays lands in per-invocation scratch memory, which costs
// software rasterisers (lavapipe) more than the filtering itself.
#ifndef PENUMBRA_SHADOW_GLSL
#define PENUMBRA_SHADOW_GLSL

#include "penumbra_moments.glsl"
#include "penumbra_shadow_types.glsl"

// The filter: a compile-time PENUMBRA_SHADOW_FILTER (one of PENUMBRA_FILTER_*), else the
// specialization constant PENUMBRA_SPEC_ID_FILTER (-1, its default: read params.z at run time).
// A pipeline made for one filter loses every other filter's code, which software rasterisers
// need to run fast.
#ifndef PENUMBRA_SHADOW_DATA
#error "define PENUMBRA_SHADOW_DATA to the PenumbraShadow block before including penumbra_shadow.glsl"
#endif
// Measurement only: PENUMBRA_MEASURE_SKIP is a bit set of main-pass features compiled out, so
// scripts/measure-main-pass.sh can time what each costs (docs/shadow-maps.md, "Where the main
// pass's time goes"). Bits here: 32 cascade selection and blend, 64 the light-space matrix, 128
// the normal offset, 256 the receiver-plane bias, 512 the filter's lookups. 0 removes nothing.
#ifndef PENUMBRA_MEASURE_SKIP
#define PENUMBRA_MEASURE_SKIP 0
#endif
#define PENUMBRA_SKIPS(bit) ((PENUMBRA_MEASURE_SKIP & (bit)) != 0)

#ifdef PENUMBRA_SHADOW_FILTER
int penumbraFilterMode() { return PENUMBRA_SHADOW_FILTER; }
#else
layout(constant_id = PENUMBRA_SPEC_ID_FILTER) const int penumbraFilterSpec = -1;
int penumbraFilterMode() { return penumbraFilterSpec >= 0 ? penumbraFilterSpec : int(PENUMBRA_SHADOW_DATA.params.z); }
#endif

float penumbraTexelWorld(int layer) { return PENUMBRA_SHADOW_DATA.texelWorld[layer / 4][layer % 4]; }
float penumbraDepthRange(int layer) { return PENUMBRA_SHADOW_DATA.depthRange[layer / 4][layer % 4]; }

// Interleaved gradient noise (Jimenez 2014): a per-pixel disk rotation with little structure.
float penumbraNoise(vec2 fragCoord) { return fract(52.9829189 * fract(dot(fragCoord, vec2(0.06711056, 0.00583715)))); }

vec2 penumbraVogel(int i, int n, float rotation) {
    float r = sqrt((float(i) + 0.5) / float(n));
    float theta = float(i) * 2.39996323 + rotation;
    return r * vec2(cos(theta), sin(theta));
}

// ---- 2D maps (directional cascades, spot) ----

float penumbraCompare2D(sampler2DArrayShadow cmp, vec2 uv, float layer, float z) {
    return texture(cmp, vec4(uv, layer, z));
}

// 2x2 bilinear PCF in the shader: four nearest compares weighted by the sub-texel position.
float penumbraBilinear2D(sampler2DArrayShadow cmp, vec2 uv, float layer, float z, float res) {
    vec2 t = uv * res - 0.5;
    vec2 f = fract(t);
    vec2 base = (floor(t) + 0.5) / res;
    float a = penumbraCompare2D(cmp, base, layer, z);
    float b = penumbraCompare2D(cmp, base + vec2(1.0 / res, 0.0), layer, z);
    float c = penumbraCompare2D(cmp, base + vec2(0.0, 1.0 / res), layer, z);
    float d = penumbraCompare2D(cmp, base + vec2(1.0 / res), layer, z);
    return mix(mix(a, b, f.x), mix(c, d, f.x), f.y);
}

// Linear depth (metres from the light's near plane or position) of a stored depth value.
float penumbraLinearDepth(int layer, float z) {
    if (PENUMBRA_SHADOW_DATA.viewForward.w > 0.5) return z * penumbraDepthRange(layer);
    float n = PENUMBRA_SHADOW_DATA.layout_.z, f = PENUMBRA_SHADOW_DATA.layout_.w;
    return n * f / (f - z * (f - n));
}

// Taps away from the centre compare against the receiver's own plane, not its centre depth
// (receiver-plane depth bias, Isidoro 2006): dz is the plane's depth gradient per unit of uv.
float penumbraTap2D(sampler2DArrayShadow cmp, vec3 ts, vec2 offsetUv, vec2 dz, float layer) {
    float z = ts.z + clamp(dot(dz, offsetUv), -0.05, 0.05);
    return penumbraCompare2D(cmp, ts.xy + offsetUv, layer, clamp(z, 0.0, 1.0));
}

// The receiver's linear depth 0..1 in a layer, as the moments hold it (penumbra_moments.glsl).
float penumbraMomentDepth(float z) {
    if (PENUMBRA_SHADOW_DATA.viewForward.w > 0.5) return z;  // orthographic: stored depth is linear
    return penumbraMomentLinear(z, PENUMBRA_SHADOW_DATA.layout_.z, PENUMBRA_SHADOW_DATA.layout_.w);
}

// `withMoments` false: the caller has no moment sampler (`moments` is any sampler2DArray, never
// read), and a Moments light takes the 2x2 compare.
float penumbraFilter2D(sampler2DArrayShadow cmp, sampler2DArray depth, sampler2DArray moments, bool withMoments, vec3 ts,
                       vec2 dz, int layer, vec2 fragCoord) {
#if PENUMBRA_SKIPS(512)
    return clamp(ts.x + ts.y + ts.z + dz.x + dz.y, 0.0, 1.0);  // the coordinates stay live, no lookup
#endif
    int filterMode = penumbraFilterMode();
    float res = PENUMBRA_SHADOW_DATA.params.w;
    float L = float(layer);
    if (filterMode == PENUMBRA_FILTER_MOMENTS && withMoments)
        return penumbraMomentVisibility(texture(moments, vec3(ts.xy, L)), penumbraMomentDepth(ts.z), PENUMBRA_SHADOW_DATA.kernel.x,
                                        PENUMBRA_SHADOW_DATA.kernel.y);
    if (filterMode == PENUMBRA_FILTER_HARD || filterMode == PENUMBRA_FILTER_BILINEAR || filterMode == PENUMBRA_FILTER_MOMENTS)
        return penumbraCompare2D(cmp, ts.xy, L, ts.z);
    if (filterMode == PENUMBRA_FILTER_BILINEAR_SHADER) return penumbraBilinear2D(cmp, ts.xy, L, ts.z, res);
    if (filterMode == PENUMBRA_FILTER_BOX) {
        int n = int(PENUMBRA_SHADOW_DATA.kernel.x), h = n / 2;
        float sum = 0.0;
        for (int y = -h; y <= h; ++y)
            for (int x = -h; x <= h; ++x) sum += penumbraTap2D(cmp, ts, vec2(x, y) / res, dz, L);
        return sum / float(n * n);
    }
    float rotation = penumbraNoise(fragCoord) * 6.2831853;
    if (filterMode == PENUMBRA_FILTER_POISSON) {
        int n = int(PENUMBRA_SHADOW_DATA.kernel.x);
        float sum = 0.0;
        for (int i = 0; i < n; ++i)
            sum += penumbraTap2D(cmp, ts, penumbraVogel(i, n, rotation) * PENUMBRA_SHADOW_DATA.kernel.y / res, dz, L);
        return sum / float(n);
    }
    // PCSS: blocker search, penumbra estimate from similar triangles, then a variable disk.
    float dR = penumbraLinearDepth(layer, ts.z);
    float texelAtReceiver = PENUMBRA_SHADOW_DATA.viewForward.w > 0.5 ? penumbraTexelWorld(layer) : penumbraTexelWorld(layer) * dR;
    float maxRadius = PENUMBRA_SHADOW_DATA.color.w;
    float search = PENUMBRA_SHADOW_DATA.viewForward.w > 0.5 ? dR * PENUMBRA_SHADOW_DATA.light.w / texelAtReceiver
                                         : PENUMBRA_SHADOW_DATA.light.w * (dR - PENUMBRA_SHADOW_DATA.layout_.z) / (PENUMBRA_SHADOW_DATA.layout_.z * texelAtReceiver);
    search = clamp(search, 1.0, maxRadius);
    int nb = int(PENUMBRA_SHADOW_DATA.kernel.z);
    float blockerSum = 0.0, blockers = 0.0;
    for (int i = 0; i < nb; ++i) {
        float d = texture(depth, vec3(ts.xy + penumbraVogel(i, nb, rotation) * search / res, L)).r;
        if (d < ts.z) {
            blockerSum += d;
            blockers += 1.0;
        }
    }
    if (blockers == 0.0) return 1.0;
    float dB = penumbraLinearDepth(layer, blockerSum / blockers);
    float penumbra = PENUMBRA_SHADOW_DATA.viewForward.w > 0.5 ? (dR - dB) * PENUMBRA_SHADOW_DATA.light.w / texelAtReceiver
                                           : PENUMBRA_SHADOW_DATA.light.w * (dR - dB) / (max(dB, 1e-6) * texelAtReceiver);
    float radius = clamp(penumbra, 1.0, maxRadius);
    int nf = int(PENUMBRA_SHADOW_DATA.kernel.w);
    float sum = 0.0;
    for (int i = 0; i < nf; ++i) sum += penumbraTap2D(cmp, ts, penumbraVogel(i, nf, rotation) * radius / res, dz, L);
    return sum / float(nf);
}

// A map texel's world size at the receiver; the normal offset is params.y of them.
float penumbraTexelAt(int layer, vec3 wsPos) {
    float texel = penumbraTexelWorld(layer);
    if (PENUMBRA_SHADOW_DATA.viewForward.w < 0.5) texel *= length(wsPos - PENUMBRA_SHADOW_DATA.light.xyz);
    return texel;
}

// A receiver's light clip coordinates in one layer, normal offset included. A vertex shader may
// compute them per vertex: clip coordinates are affine in the position, so interpolated ones are
// exact (divide per pixel); only the offset's length, which grows with the distance to a spot
// light, and the normal's length are interpolated rather than recomputed per pixel.
vec4 penumbraLightClip(int layer, vec3 wsPos, vec3 wsN) {
#if PENUMBRA_SKIPS(128)
    vec3 p = wsPos;
#else
    vec3 p = wsPos + wsN * (PENUMBRA_SHADOW_DATA.params.y * penumbraTexelAt(layer, wsPos));
#endif
#if PENUMBRA_SKIPS(64)
    return vec4(p * 0.01, 1.0);
#else
    return PENUMBRA_SHADOW_DATA.clipFromWorld[layer] * vec4(p, 1.0);
#endif
}

// The normal offset's share of penumbraLightClip: clip coordinates of the offset vector (w 0).
// A vertex shader that passes penumbraLightClip(layer, P, 0) and this for its unit normal lets
// each pixel pick the offset's side with one multiply-add: +1 on front faces, -1 on the back
// faces of double-sided surfaces.
vec4 penumbraLightClipOffset(int layer, vec3 wsPos, vec3 wsN) {
#if PENUMBRA_SKIPS(128)
    return vec4(0.0);
#elif PENUMBRA_SKIPS(64)
    return vec4(wsN * 0.01, 0.0);
#else
    return PENUMBRA_SHADOW_DATA.clipFromWorld[layer] * vec4(wsN * (PENUMBRA_SHADOW_DATA.params.y * penumbraTexelAt(layer, wsPos)), 0.0);
#endif
}

// One layer's visibility from the receiver's light clip coordinates `cs` (penumbraLightClip,
// per pixel or interpolated); wsPos and wsN serve the receiver-plane bias of the wide filters.
float penumbraLayer2DFromClip(sampler2DArrayShadow cmp, sampler2DArray depth, sampler2DArray moments, bool withMoments, vec4 cs,
                              vec3 wsPos, vec3 wsN, int layer, vec2 fragCoord) {
    if (cs.w <= 0.0) return 1.0;
    vec3 ndc = cs.xyz / cs.w;
    vec3 ts = vec3(ndc.xy * 0.5 + 0.5, ndc.z);
    if (any(lessThan(ts.xy, vec2(0.0))) || any(greaterThan(ts.xy, vec2(1.0))) || ts.z > 1.0) return 1.0;
    // The receiver plane's depth gradient in uv: map two tangent steps and solve the 2x2 system.
    vec2 dz = vec2(0.0);
    if (!PENUMBRA_SKIPS(256) && penumbraFilterMode() >= PENUMBRA_FILTER_BOX && penumbraFilterMode() <= PENUMBRA_FILTER_PCSS) {
        float texel = penumbraTexelAt(layer, wsPos);
        vec3 p = wsPos + wsN * (PENUMBRA_SHADOW_DATA.params.y * texel);
        vec3 t1 = normalize(cross(abs(wsN.y) < 0.9 ? vec3(0, 1, 0) : vec3(1, 0, 0), wsN));
        vec3 t2 = cross(wsN, t1);
        float step = texel * 4.0;
        vec4 c1 = PENUMBRA_SHADOW_DATA.clipFromWorld[layer] * vec4(p + t1 * step, 1.0), c2 = PENUMBRA_SHADOW_DATA.clipFromWorld[layer] * vec4(p + t2 * step, 1.0);
        vec3 d1 = vec3(c1.xy / c1.w * 0.5 + 0.5, c1.z / c1.w) - ts, d2 = vec3(c2.xy / c2.w * 0.5 + 0.5, c2.z / c2.w) - ts;
        float det = d1.x * d2.y - d2.x * d1.y;
        if (abs(det) > 1e-12) dz = vec2(d1.z * d2.y - d2.z * d1.y, d2.z * d1.x - d1.z * d2.x) / det;
    }
    return penumbraFilter2D(cmp, depth, moments, withMoments, vec3(ts.xy, max(ts.z, 0.0)), dz, layer, fragCoord);
}
float penumbraLayer2DFromClip(sampler2DArrayShadow cmp, sampler2DArray depth, sampler2DArray moments, vec4 cs, vec3 wsPos,
                              vec3 wsN, int layer, vec2 fragCoord) {
    return penumbraLayer2DFromClip(cmp, depth, moments, true, cs, wsPos, wsN, layer, fragCoord);
}
float penumbraLayer2DFromClip(sampler2DArrayShadow cmp, sampler2DArray depth, vec4 cs, vec3 wsPos, vec3 wsN,
                              int layer, vec2 fragCoord) {
    return penumbraLayer2DFromClip(cmp, depth, depth, false, cs, wsPos, wsN, layer, fragCoord);
}

float penumbraLayer2D(sampler2DArrayShadow cmp, sampler2DArray depth, sampler2DArray moments, bool withMoments, vec3 wsPos,
                      vec3 wsN, int layer, vec2 fragCoord) {
    return penumbraLayer2DFromClip(cmp, depth, moments, withMoments, penumbraLightClip(layer, wsPos, wsN), wsPos, wsN, layer,
                                   fragCoord);
}
float penumbraLayer2D(sampler2DArrayShadow cmp, sampler2DArray depth, vec3 wsPos, vec3 wsN, int layer, vec2 fragCoord) {
    return penumbraLayer2D(cmp, depth, depth, false, wsPos, wsN, layer, fragCoord);
}

// Cascades by view depth, blended over the last cascadeBlend of each one: the cascade to read
// and the weight of the next one (0: none).
int penumbraCascade(vec3 wsPos, out float blend) {
    int layers = int(PENUMBRA_SHADOW_DATA.layout_.x);
    blend = 0.0;
    if (PENUMBRA_SKIPS(32) || PENUMBRA_SHADOW_DATA.viewForward.w < 0.5 || layers == 1) return 0;
    float viewDepth = dot(wsPos, PENUMBRA_SHADOW_DATA.viewForward.xyz);
    int c = 0;
    while (c < layers - 1 && viewDepth > PENUMBRA_SHADOW_DATA.splits[c]) ++c;
    if (c < layers - 1) {
        float start = c == 0 ? 0.0 : PENUMBRA_SHADOW_DATA.splits[c - 1];
        float blendStart = PENUMBRA_SHADOW_DATA.splits[c] - (PENUMBRA_SHADOW_DATA.splits[c] - start) * PENUMBRA_SHADOW_DATA.layout_.y;
        if (viewDepth > blendStart) blend = (viewDepth - blendStart) / max(PENUMBRA_SHADOW_DATA.splits[c] - blendStart, 1e-6);
    }
    return c;
}

float penumbraShadow2D(sampler2DArrayShadow cmp, sampler2DArray depth, sampler2DArray moments, bool withMoments, vec3 wsPos,
                       vec3 wsN, vec2 fragCoord) {
    float blend;
    int c = penumbraCascade(wsPos, blend);
    float v = penumbraLayer2D(cmp, depth, moments, withMoments, wsPos, wsN, c, fragCoord);
    if (blend > 0.0) v = mix(v, penumbraLayer2D(cmp, depth, moments, withMoments, wsPos, wsN, c + 1, fragCoord), blend);
    return v;
}
float penumbraShadow2D(sampler2DArrayShadow cmp, sampler2DArray depth, sampler2DArray moments, vec3 wsPos, vec3 wsN,
                       vec2 fragCoord) {
    return penumbraShadow2D(cmp, depth, moments, true, wsPos, wsN, fragCoord);
}
float penumbraShadow2D(sampler2DArrayShadow cmp, sampler2DArray depth, vec3 wsPos, vec3 wsN, vec2 fragCoord) {
    return penumbraShadow2D(cmp, depth, depth, false, wsPos, wsN, fragCoord);
}

// ---- Cube maps (point lights) ----

// Stored depth of a light-to-point vector in the cube face that direction selects.
float penumbraCubeDepth(vec3 v) {
    float m = max(abs(v.x), max(abs(v.y), abs(v.z)));
    float n = PENUMBRA_SHADOW_DATA.layout_.z, f = PENUMBRA_SHADOW_DATA.layout_.w;
    return f * (m - n) / ((f - n) * m);
}

// The depth a receiver at light-to-point vector v compares against: its own, nearer the light by
// PENUMBRA_CUBE_DEPTH_MARGIN_TEXELS texels along the face axis. A surface square to a face's axis
// (a wall seen head-on, the floor straight below the light) has no depth slope in that face, so
// the light pass gives it no slope bias; a receiver that meets it at a concave corner (wall and
// floor, wall and wall) then compares against its own depth and rounding decides: acne along the
// room's corners, in D32 where a hidden face shares the corner, in D16 all along them (a D16 step
// at a cube's far plane is about 0.4 texel). The normal offset does not help there: it moves the
// lookup along the receiver's normal, across the face axis. This margin is along the axis only,
// so it moves no shadow edge sideways; a caster less than half a texel in front of a receiver (in
// depth along the axis) lets light through, as a depth bias of that size would.
#ifndef PENUMBRA_CUBE_DEPTH_MARGIN_TEXELS
#define PENUMBRA_CUBE_DEPTH_MARGIN_TEXELS 0.5
#endif
float penumbraCubeCompareDepth(vec3 v) {
    return penumbraCubeDepth(v * (1.0 - 2.0 * PENUMBRA_CUBE_DEPTH_MARGIN_TEXELS / PENUMBRA_SHADOW_DATA.params.w));
}

// A cube tap toward direction d compares against the depth of the receiver plane (point v on it,
// normal nrm, light at the origin) where d meets it.
float penumbraCubeTap(samplerCubeShadow cmp, vec3 d, vec3 v, vec3 nrm, float z) {
    float denom = dot(d, nrm);
    float zt = z;
    if (abs(denom) > 1e-4 * length(d)) {
        float t = dot(v, nrm) / denom;
        if (t > 0.0) zt = clamp(penumbraCubeCompareDepth(d * t), z - 0.05, z + 0.05);
    }
    return texture(cmp, vec4(d, clamp(zt, 0.0, 1.0)));
}

float penumbraShadowCube(samplerCubeShadow cmp, samplerCube depth, vec3 wsPos, vec3 wsN, vec2 fragCoord) {
    vec3 v0 = wsPos - PENUMBRA_SHADOW_DATA.light.xyz;
    float m0 = max(abs(v0.x), max(abs(v0.y), abs(v0.z)));
    float res = PENUMBRA_SHADOW_DATA.params.w;
    vec3 v = v0 + (PENUMBRA_SKIPS(128) ? vec3(0.0) : wsN * (PENUMBRA_SHADOW_DATA.params.y * 2.0 * m0 / res));
    float m = max(abs(v.x), max(abs(v.y), abs(v.z)));
    if (penumbraCubeDepth(v) > 1.0) return 1.0;
    float z = penumbraCubeCompareDepth(v);
    int filterMode = penumbraFilterMode();
    if (filterMode == PENUMBRA_FILTER_HARD || filterMode == PENUMBRA_FILTER_BILINEAR ||
        filterMode == PENUMBRA_FILTER_BILINEAR_SHADER || filterMode == PENUMBRA_FILTER_MOMENTS)
        return texture(cmp, vec4(v, z));
    // Offsets in the plane of the selected face: one texel is 2m/res there.
    vec3 a = abs(v);
    bool majorX = a.x >= a.y && a.x >= a.z, majorY = !majorX && a.y >= a.z;
    vec3 t1 = majorX ? vec3(0, 1, 0) : vec3(1, 0, 0);
    vec3 t2 = majorY || majorX ? vec3(0, 0, 1) : vec3(0, 1, 0);
    float texel = 2.0 * m / res;
    if (filterMode == PENUMBRA_FILTER_BOX) {
        int n = int(PENUMBRA_SHADOW_DATA.kernel.x), h = n / 2;
        float sum = 0.0;
        for (int y = -h; y <= h; ++y)
            for (int x = -h; x <= h; ++x) sum += penumbraCubeTap(cmp, v + (t1 * float(x) + t2 * float(y)) * texel, v, wsN, z);
        return sum / float(n * n);
    }
    float rotation = penumbraNoise(fragCoord) * 6.2831853;
    if (filterMode == PENUMBRA_FILTER_POISSON) {
        int n = int(PENUMBRA_SHADOW_DATA.kernel.x);
        float sum = 0.0;
        for (int i = 0; i < n; ++i) {
            vec2 o = penumbraVogel(i, n, rotation) * PENUMBRA_SHADOW_DATA.kernel.y;
            sum += penumbraCubeTap(cmp, v + (t1 * o.x + t2 * o.y) * texel, v, wsN, z);
        }
        return sum / float(n);
    }
    // PCSS with distances along the face axis.
    float n0 = PENUMBRA_SHADOW_DATA.layout_.z, f0 = PENUMBRA_SHADOW_DATA.layout_.w;
    float dR = m;
    float maxRadius = PENUMBRA_SHADOW_DATA.color.w;
    float search = clamp(PENUMBRA_SHADOW_DATA.light.w * (dR - n0) / (n0 * texel), 1.0, maxRadius);
    int nb = int(PENUMBRA_SHADOW_DATA.kernel.z);
    float blockerSum = 0.0, blockers = 0.0;
    for (int i = 0; i < nb; ++i) {
        vec2 o = penumbraVogel(i, nb, rotation) * search;
        float d = texture(depth, v + (t1 * o.x + t2 * o.y) * texel).r;
        if (d < z) {
            blockerSum += d;
            blockers += 1.0;
        }
    }
    if (blockers == 0.0) return 1.0;
    float zb = blockerSum / blockers;
    float dB = n0 * f0 / (f0 - zb * (f0 - n0));
    float radius = clamp(PENUMBRA_SHADOW_DATA.light.w * (dR - dB) / (max(dB, 1e-6) * texel), 1.0, maxRadius);
    int nf = int(PENUMBRA_SHADOW_DATA.kernel.w);
    float sum = 0.0;
    for (int i = 0; i < nf; ++i) {
        vec2 o = penumbraVogel(i, nf, rotation) * radius;
        sum += penumbraCubeTap(cmp, v + (t1 * o.x + t2 * o.y) * texel, v, wsN, z);
    }
    return sum / float(nf);
}

#endif
