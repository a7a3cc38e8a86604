// penumbra_image_diff A.png B.png [--tolerance T] [--max-fraction F] [--diff OUT.png]
// Compares two PNGs of the same size channel by channel (RGB). Pixels where any channel differs
// by more than T (0..255, default 2) are counted; exit 0 if their fraction is at most F (default
// 0.001), 1 if not, 2 on bad input. Prints the maximum difference and the fraction.
#include <stb_image.h>
#include <stb_image_write.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: penumbra_image_diff A.png B.png [--tolerance T] [--max-fraction F] [--diff OUT.png]\n");
        return 2;
    }
    int tolerance = 2;
    double maxFraction = 0.001;
    std::string diffPath;
    for (int i = 3; i + 1 < argc; i += 2) {
        if (std::strcmp(argv[i], "--tolerance") == 0) tolerance = std::atoi(argv[i + 1]);
        else if (std::strcmp(argv[i], "--max-fraction") == 0) maxFraction = std::atof(argv[i + 1]);
        else if (std::strcmp(argv[i], "--diff") == 0) diffPath = argv[i + 1];
        else {
            std::fprintf(stderr, "penumbra_image_diff: unknown option %s\n", argv[i]);
            return 2;
        }
    }
    int w[2], h[2], n[2];
    unsigned char* img[2];
    for (int k = 0; k < 2; ++k) {
        img[k] = stbi_load(argv[1 + k], &w[k], &h[k], &n[k], 4);
        if (!img[k]) {
            std::fprintf(stderr, "penumbra_image_diff: cannot read %s: %s\n", argv[1 + k], stbi_failure_reason());
            return 2;
        }
    }
    if (w[0] != w[1] || h[0] != h[1]) {
        std::fprintf(stderr, "penumbra_image_diff: sizes differ (%dx%d vs %dx%d)\n", w[0], h[0], w[1], h[1]);
        return 1;
    }
    const size_t pixels = size_t(w[0]) * size_t(h[0]);
    size_t over = 0;
    int maxDiff = 0;
    std::vector<unsigned char> diff(pixels * 4, 255);
    for (size_t p = 0; p < pixels; ++p) {
        int d = 0;
        for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(img[0][p * 4 + size_t(c)]) - int(img[1][p * 4 + size_t(c)])));
        maxDiff = std::max(maxDiff, d);
        over += d > tolerance;
        for (int c = 0; c < 3; ++c) diff[p * 4 + size_t(c)] = static_cast<unsigned char>(std::min(255, d * 16));
    }
    if (!diffPath.empty()) stbi_write_png(diffPath.c_str(), w[0], h[0], 4, diff.data(), w[0] * 4);
    const double fraction = double(over) / double(pixels);
    std::printf("max difference %d/255; %zu of %zu pixels (%.5f) above %d; limit %.5f\n", maxDiff, over, pixels, fraction,
                tolerance, maxFraction);
    stbi_image_free(img[0]);
    stbi_image_free(img[1]);
    return fraction <= maxFraction ? 0 : 1;
}
