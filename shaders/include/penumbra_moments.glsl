// penumbra_moments.glsl: moment shadow maps (Peters and Klein 2015, "Moment Shadow Mapping"), the
// Hamburger four-moment reconstruction. Installed with the headers (include/penumbra/glsl/).
// Reads no block and no sampler: ShadowPass's moment pass (shaders/moments_*.frag) makes the
// moments with penumbraMomentsOf(), penumbra_shadow.glsl reads them with penumbraMomentVisibility().
//
// The math. A filtered moment texel holds b = (E[u], E[u^2], E[u^3], E[u^4]) of the occluder
// depths the blur covered, u = 2 z - 1 for linear depth z in 0..1: centred depths keep the Hankel
// matrix below well conditioned in 32-bit floats, so the bias can be ten times smaller than with
// z itself, and a receiver close behind its occluder (a contact shadow) leaks that much less
// light (docs/shadow-maps.md, "Moment shadow maps"; docs/moment_bias_study.py). Of every depth distribution with these four moments, the
// one the Hamburger bound picks has three atoms: at the receiver's own depth zf and at the two
// roots z2 <= z3 of the polynomial c0 + c1 z + c2 z^2 whose coefficients solve B c = (1, zf,
// zf^2), B the 3x3 Hankel matrix of (1, b1, b2, b3, b4). The atoms in front of zf are the
// occluded fraction: 0 when zf <= z2; the weight of z2 when z2 < zf <= z3; one less the weight of
// zf when zf > z3. An atom's weight is the expectation of the Lagrange polynomial that is 1 there
// and 0 at the two others: w_i = (b2 - b1 (z_j + z_k) + z_j z_k) / ((z_i - z_j)(z_i - z_k)).
// Rounding makes B singular where every texel holds one depth (a flat caster, the cleared far
// plane), so b is first pulled by `bias` toward the moments of the uniform distribution on -1..1,
// (0, 1/3, 0, 1/5), whose Hankel matrix is positive definite: the mix always is.
#ifndef PENUMBRA_MOMENTS_GLSL
#define PENUMBRA_MOMENTS_GLSL

// The four moments of one linear depth z in 0..1 (of u = 2 z - 1).
vec4 penumbraMomentsOf(float z) {
    float u = 2.0 * z - 1.0;
    float u2 = u * u;
    return vec4(u, u2, u2 * u, u2 * u2);
}

// A perspective map's stored depth (Vulkan 0..1, near n, far f) as linear depth 0..1 between
// them: moments are taken of linear depth, so a blur averages distances, not a hyperbola.
float penumbraMomentLinear(float z, float n, float f) {
    float d = n * f / (f - z * (f - n));
    return clamp((d - n) / (f - n), 0.0, 1.0);
}

// Visibility 0..1 of a receiver at linear depth `depth` (0..1) from the filtered moments b. `bleed` cuts
// visibility below it to 0 and rescales the rest (light bleeding reduction, as for variance
// shadow maps): it removes the faint light where several occluders overlap, and sharpens edges.
float penumbraMomentVisibility(vec4 b, float depth, float bias, float bleed) {
    float zf = 2.0 * depth - 1.0;
    b = mix(b, vec4(0.0, 1.0 / 3.0, 0.0, 0.2), bias);
    // B = L D L^T with L unit lower triangular: L21 = b1, L31 = b2, L32; D = (1, d2, d3).
    // d2 and d3 are positive after the bias; the floors only keep rounding from dividing by 0.
    float d2 = max(b.y - b.x * b.x, 1e-10);
    float l32 = (b.z - b.x * b.y) / d2;
    float d3 = max((b.w - b.y * b.y) - l32 * l32 * d2, 1e-12);
    // Solve L y = (1, zf, zf^2), then D, then L^T c = y.
    float y2 = zf - b.x;
    float y3 = zf * zf - b.y - l32 * y2;
    float c2 = y3 / d3;
    float c1 = y2 / d2 - l32 * c2;
    float c0 = 1.0 - b.x * c1 - b.y * c2;
    // The roots of c0 + c1 z + c2 z^2 (c2 > 0 for a positive definite B).
    float p = c1 / c2, q = c0 / c2;
    float r = sqrt(max(0.25 * p * p - q, 0.0));
    float z2 = -0.5 * p - r, z3 = -0.5 * p + r;
    float occluded = 0.0;
    if (zf > z3) occluded = 1.0 - (b.y - b.x * (z2 + z3) + z2 * z3) / ((zf - z2) * (zf - z3));
    else if (zf > z2) occluded = (b.y - b.x * (zf + z3) + zf * z3) / ((z2 - zf) * (z2 - z3));
    float v = 1.0 - clamp(occluded, 0.0, 1.0);
    return clamp((v - bleed) / (1.0 - bleed), 0.0, 1.0);
}

#endif
