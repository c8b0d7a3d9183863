/*
 * abtf_c_test: exercises the C ABI (native/include/abtf.h) from C, under AddressSanitizer and UBSan.
 *
 * Built and run by `cargo xtask c-abi` (xtask/src/c_abi.rs), which writes the fixtures:
 *   abtf_c_test VALID LZ4_MIPS CORRUPT_LAYER CORRUPT_HEADER TRUNCATED
 * VALID and LZ4_MIPS hold the same material: theta = {0, 30, 60}, phi = {0, 120, 240}, 8 x 4 texels,
 * RGBA16F, every grid layer one constant colour (layer_colour below), metadata name "c-abi-fixture",
 * size 40 x 20 mm, observer fall-off strength 0.5, exponent 2. VALID is uncompressed with mip 0 only;
 * LZ4_MIPS is LZ4-compressed with a full mip chain. CORRUPT_LAYER is VALID with one byte of layer 4
 * mip 0 flipped, CORRUPT_HEADER with one header byte flipped, TRUNCATED its first 100 bytes.
 *
 * Prints one line per failed check and "N passed, M failed" last; exits 1 if any check failed.
 */
#include "abtf.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int passed = 0;
static int failed = 0;

static void check_at(int ok, int line, const char *what) {
    if (ok) {
        passed++;
    } else {
        failed++;
        printf("FAILED (line %d): %s\n", line, what);
    }
}
#define CHECK(cond) check_at((cond) ? 1 : 0, __LINE__, #cond)

static const double PI = 3.14159265358979323846;

/* The last error message of this thread (a static copy). */
static const char *last_error(void) {
    static char buf[1024];
    abtf_last_error_message(buf, sizeof buf);
    return buf;
}

/* A call returned `expected`; for a failure, the thread's message is set and names `function`. */
static void expect_status_at(AbtfStatus got, AbtfStatus expected, const char *function, int line,
                             const char *call) {
    char what[512];
    snprintf(what, sizeof what, "%s returned %s, expected %s", call, abtf_status_name(got),
             abtf_status_name(expected));
    check_at(got == expected, line, what);
    if (expected != ABTF_STATUS_OK) {
        const char *msg = last_error();
        size_t len = abtf_last_error_message(NULL, 0);
        snprintf(what, sizeof what, "%s: a non-empty message naming %s (got \"%s\")", call, function, msg);
        check_at(len > 0 && strlen(msg) > 0 && strncmp(msg, function, strlen(function)) == 0, line, what);
    }
}
#define EXPECT_STATUS(call, expected, function) \
    expect_status_at((call), (expected), (function), __LINE__, #call)

/* The message contains `needle`. */
#define EXPECT_MESSAGE_HAS(needle) check_at(strstr(last_error(), (needle)) != NULL, __LINE__, \
                                            "the last error message contains \"" needle "\"")

/* ------------------------------------------------------------------------------------------------ */
/* The fixture's colours: xtask/src/c_abi.rs writes the same function. */

enum { THETA_COUNT = 3, PHI_COUNT = 3, GRID_LAYERS = 9, LAYER_COUNT = 10, POLE = 9 };
static const float THETA[THETA_COUNT] = {0.0f, 30.0f, 60.0f};
static const float PHI[PHI_COUNT] = {0.0f, 120.0f, 240.0f};

static void layer_colour(uint32_t layer, double rgb[3]) {
    if (layer == POLE) { /* the pole layer: the mean of ring 0 (layers 0..2) */
        double a[3], b[3], c[3];
        layer_colour(0, a);
        layer_colour(1, b);
        layer_colour(2, c);
        for (int i = 0; i < 3; i++) rgb[i] = (a[i] + b[i] + c[i]) / 3.0;
        return;
    }
    rgb[0] = (layer + 1) / 16.0;
    rgb[1] = (layer % 3) / 4.0 + 0.125;
    rgb[2] = 1.0 - layer / 16.0;
}

/* IEEE 754 binary16 (little-endian bytes) to double. */
static double half_to_double(const unsigned char *p) {
    unsigned h = (unsigned)p[0] | ((unsigned)p[1] << 8);
    unsigned sign = h >> 15, exp = (h >> 10) & 0x1f, man = h & 0x3ff;
    double v;
    if (exp == 0) {
        v = ldexp((double)man, -24);
    } else if (exp == 31) {
        v = man ? NAN : INFINITY;
    } else {
        v = ldexp((double)(man | 0x400), (int)exp - 25);
    }
    return sign ? -v : v;
}

/* ------------------------------------------------------------------------------------------------ */
/* The bilinear lookup rules of native/src/lookup.rs, restated for this grid (theta[0] = 0 is the pole
 * node; ring nodes are theta[1..]). */

typedef struct {
    int count;
    uint32_t layers[4];
    double weights[4];
} Taps;

static void push(Taps *t, uint32_t layer, double w) {
    t->layers[t->count] = layer;
    t->weights[t->count] = w;
    t->count++;
}

/* The azimuths bracketing phi (wrapping) and the weight of the second. */
static void phi_bracket(double phi, uint32_t *p0, uint32_t *p1, double *w) {
    double first = PHI[0], last = PHI[PHI_COUNT - 1];
    if (phi < first || phi >= last) {
        double span = first + 360.0 - last;
        double off = phi >= last ? phi - last : phi + 360.0 - last;
        *p0 = PHI_COUNT - 1;
        *p1 = 0;
        *w = off / span;
        return;
    }
    uint32_t j = 0;
    while (j + 1 < PHI_COUNT && PHI[j + 1] <= phi) j++;
    *p0 = j;
    *p1 = j + 1;
    *w = (phi - PHI[j]) / (PHI[j + 1] - PHI[j]);
}

static void ring(Taps *t, uint32_t r, double phi, double scale) {
    uint32_t p0, p1;
    double w;
    phi_bracket(phi, &p0, &p1, &w);
    push(t, r * PHI_COUNT + p0, scale * (1.0 - w));
    push(t, r * PHI_COUNT + p1, scale * w);
}

static Taps expected_bilinear(double theta, double phi) {
    Taps t = {0, {0}, {0}};
    const uint32_t first = 1, last = THETA_COUNT - 1;
    if (theta < THETA[first]) { /* pole blend */
        double w = theta / THETA[first];
        push(&t, POLE, 1.0 - w);
        ring(&t, first, phi, w);
    } else if (theta >= THETA[last]) { /* grazing fade to 0 at 90 degrees */
        ring(&t, last, phi, (90.0 - theta) / (90.0 - THETA[last]));
    } else {
        uint32_t i = first;
        while (THETA[i + 1] <= theta) i++;
        double w = (theta - THETA[i]) / (THETA[i + 1] - THETA[i]);
        ring(&t, i, phi, 1.0 - w);
        ring(&t, i + 1, phi, w);
    }
    return t;
}

static void direction(double theta_deg, double phi_deg, float out[3]) {
    double t = theta_deg * PI / 180.0, p = phi_deg * PI / 180.0;
    out[0] = (float)(sin(t) * cos(p));
    out[1] = (float)(sin(t) * sin(p));
    out[2] = (float)cos(t);
}

/* ------------------------------------------------------------------------------------------------ */

static void check_info(const AbtfMaterial *m, uint32_t mip_count, uint64_t all_mips_bytes) {
    AbtfInfo info;
    memset(&info, 0xAB, sizeof info);
    EXPECT_STATUS(abtf_get_info(m, &info), ABTF_STATUS_OK, "abtf_get_info");
    CHECK(info.width == 8);
    CHECK(info.height == 4);
    CHECK(info.theta_count == THETA_COUNT);
    CHECK(info.phi_count == PHI_COUNT);
    CHECK(info.layer_count == LAYER_COUNT);
    CHECK(info.mip_count == mip_count);
    CHECK(info.texel_format == 3); /* RGBA16F */
    CHECK(info.bytes_per_texel == 8);
    CHECK(info.pole_node == POLE);
    CHECK(info.node_count == THETA_COUNT * PHI_COUNT + 1 && info.node_count == LAYER_COUNT); /* raw: node i = layer i */
    CHECK(info.layer_texel_format == 3); /* abtf_read_layer gives the stored RGBA16F */
    CHECK(sizeof info == 88);
    CHECK(info.cosine_included == 1);
    CHECK(info.layer_bytes == 8 * 4 * 8);
    CHECK(info.layer_bytes_all_mips == all_mips_bytes);
    CHECK(info.size_mm[0] == 40.0f && info.size_mm[1] == 20.0f);
    CHECK(info.falloff_strength == 0.5f);
    CHECK(info.falloff_exponent == 2.0f);
    CHECK(info.version_major == 1);
    CHECK(info.version_minor == 0);
}

static void check_angles(const AbtfMaterial *m) {
    float theta[4] = {-1, -1, -1, -1}, phi[4] = {-1, -1, -1, -1};
    EXPECT_STATUS(abtf_get_angles(m, theta, 4, phi, 4), ABTF_STATUS_OK, "abtf_get_angles");
    for (int i = 0; i < THETA_COUNT; i++) CHECK(theta[i] == THETA[i]);
    for (int i = 0; i < PHI_COUNT; i++) CHECK(phi[i] == PHI[i]);
    CHECK(theta[3] == -1 && phi[3] == -1); /* nothing written past the count */
    EXPECT_STATUS(abtf_get_angles(m, theta, 2, phi, 4), ABTF_STATUS_INVALID_ARGUMENT, "abtf_get_angles");
    EXPECT_MESSAGE_HAS("theta_capacity");
    CHECK(theta[0] == 0 && theta[1] == 0 && phi[0] == 0 && phi[1] == 0); /* zeroed on failure */
    EXPECT_STATUS(abtf_get_angles(m, theta, 3, phi, 2), ABTF_STATUS_INVALID_ARGUMENT, "abtf_get_angles");
    EXPECT_MESSAGE_HAS("phi_capacity");
}

/* Reads every layer and mip and checks every texel against the fixture's colour. */
static void check_layers(const AbtfMaterial *m, uint32_t mip_count) {
    for (uint32_t mip = 0; mip < mip_count; mip++) {
        size_t size = 0;
        EXPECT_STATUS(abtf_layer_size(m, mip, &size), ABTF_STATUS_OK, "abtf_layer_size");
        size_t w = 8u >> mip ? 8u >> mip : 1u, h = 4u >> mip ? 4u >> mip : 1u;
        CHECK(size == w * h * 8);
        unsigned char *buf = malloc(size);
        CHECK(buf != NULL);
        if (buf == NULL) return;
        for (uint32_t layer = 0; layer < LAYER_COUNT; layer++) {
            AbtfStatus st = abtf_read_layer(m, layer, mip, buf, size);
            EXPECT_STATUS(st, ABTF_STATUS_OK, "abtf_read_layer");
            if (st != ABTF_STATUS_OK) continue;
            /* Not a block file: as stored is the same bytes. */
            size_t stored_size = 0;
            EXPECT_STATUS(abtf_stored_layer_size(m, mip, &stored_size), ABTF_STATUS_OK, "abtf_stored_layer_size");
            CHECK(stored_size == size);
            unsigned char *stored = malloc(size);
            CHECK(stored != NULL);
            if (stored != NULL) {
                EXPECT_STATUS(abtf_read_stored_layer(m, layer, mip, stored, size), ABTF_STATUS_OK,
                              "abtf_read_stored_layer");
                CHECK(memcmp(stored, buf, size) == 0);
                EXPECT_STATUS(abtf_read_stored_layer(m, layer, mip, stored, size - 1), ABTF_STATUS_INVALID_ARGUMENT,
                              "abtf_read_stored_layer");
                free(stored);
            }
            double c[3];
            layer_colour(layer, c);
            /* Grid layers are exact in binary16; the pole layer is a mean, rounded once more. */
            double tol = layer == POLE ? 1e-3 : 0.0;
            int all_ok = 1;
            for (size_t t = 0; t < w * h; t++) {
                for (int ch = 0; ch < 3; ch++) {
                    if (fabs(half_to_double(buf + 8 * t + 2 * ch) - c[ch]) > tol) all_ok = 0;
                }
                if (half_to_double(buf + 8 * t + 6) != 1.0) all_ok = 0;
            }
            char what[128];
            snprintf(what, sizeof what, "every texel of layer %u mip %u has the layer's colour", layer, mip);
            check_at(all_ok, __LINE__, what);
        }
        free(buf);
    }
}

/* abtf_lookup agrees with the rules restated above, and abtf_evaluate with the blend of colours. */
static void check_bilinear(const AbtfMaterial *m, double theta, double phi) {
    float light[3];
    direction(theta, phi, light);
    const float view[3] = {0.0f, 0.0f, 1.0f}; /* along the normal: fall-off factor exactly 1 */
    Taps want = expected_bilinear(theta, phi);
    char what[256];

    AbtfLookup got;
    EXPECT_STATUS(abtf_lookup(m, light, ABTF_INTERPOLATION_BILINEAR, &got), ABTF_STATUS_OK, "abtf_lookup");
    double sum = 0.0, want_sum = 0.0;
    for (uint32_t i = 0; i < got.count; i++) sum += got.weights[i];
    for (int i = 0; i < want.count; i++) want_sum += want.weights[i];
    snprintf(what, sizeof what, "lookup (%g, %g): %u taps, weights sum %.6f, expected %d taps summing %.6f",
             theta, phi, got.count, sum, want.count, want_sum);
    check_at(got.count == (uint32_t)want.count && fabs(sum - want_sum) < 1e-5, __LINE__, what);
    if (theta < 60.0) {
        snprintf(what, sizeof what, "lookup (%g, %g): weights sum to 1 (%.7f)", theta, phi, sum);
        check_at(fabs(sum - 1.0) < 1e-5, __LINE__, what);
    }
    for (int i = 0; i < want.count && i < (int)got.count; i++) {
        snprintf(what, sizeof what, "lookup (%g, %g) tap %d: layer %u weight %.6f, expected layer %u weight %.6f",
                 theta, phi, i, got.nodes[i], got.weights[i], want.layers[i], want.weights[i]);
        check_at(got.nodes[i] == want.layers[i] && fabs(got.weights[i] - want.weights[i]) < 1e-4, __LINE__,
                 what);
    }

    double expect[3] = {0, 0, 0};
    for (int i = 0; i < want.count; i++) {
        double c[3];
        layer_colour(want.layers[i], c);
        for (int ch = 0; ch < 3; ch++) expect[ch] += want.weights[i] * c[ch];
    }
    float rgb[3] = {-1, -1, -1};
    EXPECT_STATUS(abtf_evaluate(m, 0.3f, 0.7f, light, view, ABTF_INTERPOLATION_BILINEAR, rgb), ABTF_STATUS_OK,
                  "abtf_evaluate");
    snprintf(what, sizeof what, "evaluate (%g, %g) = (%.5f, %.5f, %.5f), expected (%.5f, %.5f, %.5f)", theta,
             phi, rgb[0], rgb[1], rgb[2], expect[0], expect[1], expect[2]);
    check_at(fabs(rgb[0] - expect[0]) < 1e-3 && fabs(rgb[1] - expect[1]) < 1e-3 &&
                 fabs(rgb[2] - expect[2]) < 1e-3,
             __LINE__, what);
}

static void check_evaluation(const AbtfMaterial *m) {
    check_bilinear(m, 40.0, 150.0); /* strictly inside: rings 30/60, azimuths 120/240 */
    check_bilinear(m, 45.0, 60.0);  /* the middle of a cell: four weights of 1/4 */
    check_bilinear(m, 10.0, 300.0); /* below the first ring: pole blend, across the 240/360 seam */
    check_bilinear(m, 75.0, 20.0);  /* past the last ring: grazing fade to 0 at 90 degrees */

    float light[3], rgb[3];
    direction(40.0, 150.0, light);

    /* Nearest: ring 30 is nearer than 60, azimuth 120 nearer than 240: layer 1 * 3 + 1 = 4. */
    AbtfLookup got;
    EXPECT_STATUS(abtf_lookup(m, light, ABTF_INTERPOLATION_NEAREST, &got), ABTF_STATUS_OK, "abtf_lookup");
    CHECK(got.count == 1 && got.nodes[0] == 4 && got.weights[0] == 1.0f);

    /* The observer fall-off: a view 60 degrees off the normal, strength 0.5, exponent 2:
     * f = 1 - 0.5 * (1 - cos(60)^2) = 0.625, for the file's fall-off and the same one passed in. */
    float view60[3];
    direction(60.0, 0.0, view60);
    const float up[3] = {0.0f, 0.0f, 1.0f};
    float base[3];
    EXPECT_STATUS(abtf_evaluate(m, 0.5f, 0.5f, light, up, ABTF_INTERPOLATION_BILINEAR, base), ABTF_STATUS_OK,
                  "abtf_evaluate");
    EXPECT_STATUS(abtf_evaluate(m, 0.5f, 0.5f, light, view60, ABTF_INTERPOLATION_BILINEAR, rgb), ABTF_STATUS_OK,
                  "abtf_evaluate");
    CHECK(fabs(rgb[0] - 0.625 * base[0]) < 1e-5 && fabs(rgb[2] - 0.625 * base[2]) < 1e-5);
    AbtfFalloff falloff = {0.5f, 2.0f};
    float rgb2[3];
    EXPECT_STATUS(abtf_evaluate_with_falloff(m, 0.5f, 0.5f, light, view60, ABTF_INTERPOLATION_BILINEAR, &falloff,
                                             rgb2),
                  ABTF_STATUS_OK, "abtf_evaluate_with_falloff");
    CHECK(rgb2[0] == rgb[0] && rgb2[1] == rgb[1] && rgb2[2] == rgb[2]);
    AbtfFalloff off = {0.0f, 1.0f};
    EXPECT_STATUS(abtf_evaluate_with_falloff(m, 0.5f, 0.5f, light, view60, ABTF_INTERPOLATION_BILINEAR, &off, rgb2),
                  ABTF_STATUS_OK, "abtf_evaluate_with_falloff");
    CHECK(rgb2[0] == base[0] && rgb2[1] == base[1] && rgb2[2] == base[2]);

    /* A light below the horizon (and exactly at it) gives exactly 0 and no taps. */
    const float below[3] = {0.3f, 0.2f, -0.5f};
    const float horizon[3] = {1.0f, 0.0f, 0.0f};
    for (int k = 0; k < 2; k++) {
        const float *l = k == 0 ? below : horizon;
        rgb[0] = rgb[1] = rgb[2] = -1.0f;
        EXPECT_STATUS(abtf_evaluate(m, 0.5f, 0.5f, l, up, ABTF_INTERPOLATION_BILINEAR, rgb), ABTF_STATUS_OK,
                      "abtf_evaluate");
        CHECK(rgb[0] == 0.0f && rgb[1] == 0.0f && rgb[2] == 0.0f);
        got.count = 99;
        EXPECT_STATUS(abtf_lookup(m, l, ABTF_INTERPOLATION_BILINEAR, &got), ABTF_STATUS_OK, "abtf_lookup");
        CHECK(got.count == 0);
    }
    /* A scaled light gives the same result (directions are normalised). */
    const float scaled[3] = {light[0] * 1000.0f, light[1] * 1000.0f, light[2] * 1000.0f};
    EXPECT_STATUS(abtf_evaluate(m, 0.5f, 0.5f, scaled, up, ABTF_INTERPOLATION_BILINEAR, rgb), ABTF_STATUS_OK,
                  "abtf_evaluate");
    CHECK(fabs(rgb[0] - base[0]) < 1e-6 && fabs(rgb[1] - base[1]) < 1e-6 && fabs(rgb[2] - base[2]) < 1e-6);
}

static void check_metadata(const AbtfMaterial *m) {
    size_t len = 12345;
    EXPECT_STATUS(abtf_get_metadata_json(m, NULL, 0, &len), ABTF_STATUS_INVALID_ARGUMENT,
                  "abtf_get_metadata_json");
    CHECK(len > 0 && len != 12345);
    char small[5] = {'x', 'x', 'x', 'x', 'x'};
    size_t len2 = 0;
    EXPECT_STATUS(abtf_get_metadata_json(m, small, sizeof small, &len2), ABTF_STATUS_INVALID_ARGUMENT,
                  "abtf_get_metadata_json");
    CHECK(len2 == len);
    CHECK(small[0] == '\0');
    char *json = malloc(len + 1);
    CHECK(json != NULL);
    if (json == NULL) return;
    EXPECT_STATUS(abtf_get_metadata_json(m, json, len, &len2), ABTF_STATUS_INVALID_ARGUMENT,
                  "abtf_get_metadata_json"); /* no room for the NUL */
    EXPECT_STATUS(abtf_get_metadata_json(m, json, len + 1, &len2), ABTF_STATUS_OK, "abtf_get_metadata_json");
    CHECK(len2 == len && strlen(json) == len);
    CHECK(json[0] == '{');
    CHECK(strstr(json, "\"c-abi-fixture\"") != NULL);
    CHECK(strstr(json, "\"observer_falloff\"") != NULL);
    free(json);
}

/* Every pointer argument, NULL in turn. */
static void check_null_arguments(const AbtfMaterial *m, const char *path) {
    AbtfMaterial *out = (AbtfMaterial *)&out; /* any non-NULL value: must come back NULL */
    EXPECT_STATUS(abtf_open(NULL, &out), ABTF_STATUS_NULL_ARGUMENT, "abtf_open");
    EXPECT_MESSAGE_HAS("path_utf8");
    CHECK(out == NULL);
    EXPECT_STATUS(abtf_open(path, NULL), ABTF_STATUS_NULL_ARGUMENT, "abtf_open");
    EXPECT_MESSAGE_HAS("out_material");
    AbtfLimits limits;
    EXPECT_STATUS(abtf_default_limits(NULL), ABTF_STATUS_NULL_ARGUMENT, "abtf_default_limits");
    EXPECT_STATUS(abtf_default_limits(&limits), ABTF_STATUS_OK, "abtf_default_limits");
    out = (AbtfMaterial *)&out;
    EXPECT_STATUS(abtf_open_with_limits(path, NULL, &out), ABTF_STATUS_NULL_ARGUMENT, "abtf_open_with_limits");
    EXPECT_MESSAGE_HAS("limits");
    CHECK(out == NULL);
    EXPECT_STATUS(abtf_open_with_limits(NULL, &limits, &out), ABTF_STATUS_NULL_ARGUMENT, "abtf_open_with_limits");
    EXPECT_STATUS(abtf_open_with_limits(path, &limits, NULL), ABTF_STATUS_NULL_ARGUMENT, "abtf_open_with_limits");

    AbtfInfo info;
    float theta[3], phi[3], rgb[3] = {1, 1, 1};
    size_t n = 7;
    unsigned char byte;
    char text[8];
    AbtfLookup lookup;
    AbtfFalloff falloff = {0.25f, 1.0f};
    const float l[3] = {0.1f, 0.2f, 0.9f}, v[3] = {0.0f, 0.0f, 1.0f};
    const AbtfInterpolation B = ABTF_INTERPOLATION_BILINEAR;

    EXPECT_STATUS(abtf_get_info(NULL, &info), ABTF_STATUS_NULL_ARGUMENT, "abtf_get_info");
    EXPECT_MESSAGE_HAS("material is NULL");
    EXPECT_STATUS(abtf_get_info(m, NULL), ABTF_STATUS_NULL_ARGUMENT, "abtf_get_info");
    EXPECT_MESSAGE_HAS("out_info");
    EXPECT_STATUS(abtf_get_angles(NULL, theta, 3, phi, 3), ABTF_STATUS_NULL_ARGUMENT, "abtf_get_angles");
    EXPECT_STATUS(abtf_get_angles(m, NULL, 3, phi, 3), ABTF_STATUS_NULL_ARGUMENT, "abtf_get_angles");
    EXPECT_MESSAGE_HAS("theta_deg");
    EXPECT_STATUS(abtf_get_angles(m, theta, 3, NULL, 3), ABTF_STATUS_NULL_ARGUMENT, "abtf_get_angles");
    EXPECT_MESSAGE_HAS("phi_deg");
    EXPECT_STATUS(abtf_layer_size(NULL, 0, &n), ABTF_STATUS_NULL_ARGUMENT, "abtf_layer_size");
    CHECK(n == 0);
    EXPECT_STATUS(abtf_layer_size(m, 0, NULL), ABTF_STATUS_NULL_ARGUMENT, "abtf_layer_size");
    EXPECT_MESSAGE_HAS("out_bytes");
    EXPECT_STATUS(abtf_read_layer(NULL, 0, 0, &byte, 1), ABTF_STATUS_NULL_ARGUMENT, "abtf_read_layer");
    EXPECT_STATUS(abtf_read_layer(m, 0, 0, NULL, 256), ABTF_STATUS_NULL_ARGUMENT, "abtf_read_layer");
    EXPECT_MESSAGE_HAS("dst");
    EXPECT_STATUS(abtf_get_metadata_json(NULL, text, sizeof text, &n), ABTF_STATUS_NULL_ARGUMENT,
                  "abtf_get_metadata_json");
    EXPECT_STATUS(abtf_get_metadata_json(m, text, sizeof text, NULL), ABTF_STATUS_NULL_ARGUMENT,
                  "abtf_get_metadata_json");
    EXPECT_MESSAGE_HAS("out_len");
    EXPECT_STATUS(abtf_get_metadata_json(m, NULL, 8, &n), ABTF_STATUS_NULL_ARGUMENT, "abtf_get_metadata_json");
    EXPECT_MESSAGE_HAS("buf");
    EXPECT_STATUS(abtf_lookup(NULL, l, B, &lookup), ABTF_STATUS_NULL_ARGUMENT, "abtf_lookup");
    EXPECT_STATUS(abtf_lookup(m, NULL, B, &lookup), ABTF_STATUS_NULL_ARGUMENT, "abtf_lookup");
    EXPECT_MESSAGE_HAS("light_ts");
    EXPECT_STATUS(abtf_lookup(m, l, B, NULL), ABTF_STATUS_NULL_ARGUMENT, "abtf_lookup");
    EXPECT_MESSAGE_HAS("out_lookup");
    EXPECT_STATUS(abtf_evaluate(NULL, 0.5f, 0.5f, l, v, B, rgb), ABTF_STATUS_NULL_ARGUMENT, "abtf_evaluate");
    CHECK(rgb[0] == 0 && rgb[1] == 0 && rgb[2] == 0);
    EXPECT_STATUS(abtf_evaluate(m, 0.5f, 0.5f, NULL, v, B, rgb), ABTF_STATUS_NULL_ARGUMENT, "abtf_evaluate");
    EXPECT_STATUS(abtf_evaluate(m, 0.5f, 0.5f, l, NULL, B, rgb), ABTF_STATUS_NULL_ARGUMENT, "abtf_evaluate");
    EXPECT_MESSAGE_HAS("view_ts");
    EXPECT_STATUS(abtf_evaluate(m, 0.5f, 0.5f, l, v, B, NULL), ABTF_STATUS_NULL_ARGUMENT, "abtf_evaluate");
    EXPECT_MESSAGE_HAS("out_rgb");
    EXPECT_STATUS(abtf_evaluate_with_falloff(NULL, 0.5f, 0.5f, l, v, B, &falloff, rgb), ABTF_STATUS_NULL_ARGUMENT,
                  "abtf_evaluate_with_falloff");
    EXPECT_STATUS(abtf_evaluate_with_falloff(m, 0.5f, 0.5f, NULL, v, B, &falloff, rgb), ABTF_STATUS_NULL_ARGUMENT,
                  "abtf_evaluate_with_falloff");
    EXPECT_STATUS(abtf_evaluate_with_falloff(m, 0.5f, 0.5f, l, NULL, B, &falloff, rgb), ABTF_STATUS_NULL_ARGUMENT,
                  "abtf_evaluate_with_falloff");
    rgb[0] = rgb[1] = rgb[2] = 7.0f;
    EXPECT_STATUS(abtf_evaluate_with_falloff(m, 0.5f, 0.5f, l, v, B, NULL, rgb), ABTF_STATUS_NULL_ARGUMENT,
                  "abtf_evaluate_with_falloff");
    EXPECT_MESSAGE_HAS("falloff");
    CHECK(rgb[0] == 0 && rgb[1] == 0 && rgb[2] == 0); /* zeroed on every failure, a NULL falloff too */
    rgb[0] = rgb[1] = rgb[2] = 7.0f;
    EXPECT_STATUS(abtf_evaluate_with_falloff(m, 0.5f, 0.5f, NULL, v, B, &falloff, rgb), ABTF_STATUS_NULL_ARGUMENT,
                  "abtf_evaluate_with_falloff");
    CHECK(rgb[0] == 0 && rgb[1] == 0 && rgb[2] == 0);
    EXPECT_STATUS(abtf_evaluate_with_falloff(m, 0.5f, 0.5f, l, v, B, &falloff, NULL), ABTF_STATUS_NULL_ARGUMENT,
                  "abtf_evaluate_with_falloff");
    uint64_t previous = 5;
    EXPECT_STATUS(abtf_set_decode_cache_budget(NULL, 0, &previous), ABTF_STATUS_NULL_ARGUMENT,
                  "abtf_set_decode_cache_budget");
    CHECK(previous == 0);
    abtf_close(NULL); /* a no-op */
    CHECK(1);
}

/* The decode cache is bounded per material: with no cache, evaluation gives the same values. */
static void check_decode_cache_budget(const AbtfMaterial *m) {
    float light[3], view[3] = {0, 0, 1}, cached[3], uncached[3];
    direction(40.0, 150.0, light);
    EXPECT_STATUS(abtf_evaluate(m, 0.3f, 0.7f, light, view, ABTF_INTERPOLATION_BILINEAR, cached), ABTF_STATUS_OK,
                  "abtf_evaluate");
    uint64_t previous = 0;
    EXPECT_STATUS(abtf_set_decode_cache_budget(m, 0, &previous), ABTF_STATUS_OK, "abtf_set_decode_cache_budget");
    CHECK(previous == (uint64_t)1 << 30); /* the default: 1 GiB */
    EXPECT_STATUS(abtf_evaluate(m, 0.3f, 0.7f, light, view, ABTF_INTERPOLATION_BILINEAR, uncached), ABTF_STATUS_OK,
                  "abtf_evaluate");
    CHECK(memcmp(cached, uncached, sizeof cached) == 0);
    EXPECT_STATUS(abtf_set_decode_cache_budget(m, (uint64_t)1 << 30, NULL), ABTF_STATUS_OK,
                  "abtf_set_decode_cache_budget");
    EXPECT_STATUS(abtf_set_decode_cache_budget(m, (uint64_t)1 << 30, &previous), ABTF_STATUS_OK,
                  "abtf_set_decode_cache_budget");
    CHECK(previous == (uint64_t)1 << 30);
}

/* Arguments that are wrong in value. */
static void check_invalid_arguments(const AbtfMaterial *m) {
    unsigned char buf[256];
    size_t n = 99;
    memset(buf, 0x5A, sizeof buf);
    EXPECT_STATUS(abtf_read_layer(m, 0, 0, buf, 255), ABTF_STATUS_INVALID_ARGUMENT, "abtf_read_layer");
    EXPECT_MESSAGE_HAS("needs 256 bytes");
    CHECK(buf[0] == 0x5A); /* nothing written to a short buffer */
    EXPECT_STATUS(abtf_read_layer(m, LAYER_COUNT, 0, buf, sizeof buf), ABTF_STATUS_INVALID_ARGUMENT,
                  "abtf_read_layer");
    EXPECT_MESSAGE_HAS("layer 10");
    EXPECT_STATUS(abtf_read_layer(m, 0, 1, buf, sizeof buf), ABTF_STATUS_INVALID_ARGUMENT, "abtf_read_layer");
    EXPECT_MESSAGE_HAS("mip 1");
    EXPECT_STATUS(abtf_layer_size(m, 1, &n), ABTF_STATUS_INVALID_ARGUMENT, "abtf_layer_size");
    CHECK(n == 0);

    const float up[3] = {0.0f, 0.0f, 1.0f};
    float light[3];
    direction(40.0, 150.0, light);
    const float zero[3] = {0.0f, 0.0f, 0.0f};
    const float nan_light[3] = {0.1f, NAN, 0.9f};
    const float inf_light[3] = {INFINITY, 0.0f, 1.0f};
    const float *bad[3] = {zero, nan_light, inf_light};
    float rgb[3];
    AbtfLookup lookup;

    /* mode 7 is no AbtfInterpolation: passed through a variable, as a C caller could. */
    uint32_t seven = 7;
    rgb[0] = rgb[1] = rgb[2] = 1.0f;
    EXPECT_STATUS(abtf_evaluate(m, 0.5f, 0.5f, light, up, (AbtfInterpolation)seven, rgb),
                  ABTF_STATUS_INVALID_ARGUMENT, "abtf_evaluate");
    EXPECT_MESSAGE_HAS("mode 7");
    CHECK(rgb[0] == 0 && rgb[1] == 0 && rgb[2] == 0);
    lookup.count = 3;
    lookup.weights[0] = 1.0f;
    EXPECT_STATUS(abtf_lookup(m, light, (AbtfInterpolation)seven, &lookup), ABTF_STATUS_INVALID_ARGUMENT,
                  "abtf_lookup");
    CHECK(lookup.count == 0 && lookup.weights[0] == 0.0f);

    for (int k = 0; k < 3; k++) {
        rgb[0] = rgb[1] = rgb[2] = 1.0f;
        EXPECT_STATUS(abtf_evaluate(m, 0.5f, 0.5f, bad[k], up, ABTF_INTERPOLATION_BILINEAR, rgb),
                      ABTF_STATUS_INVALID_ARGUMENT, "abtf_evaluate");
        CHECK(rgb[0] == 0 && rgb[1] == 0 && rgb[2] == 0);
        lookup.count = 3;
        EXPECT_STATUS(abtf_lookup(m, bad[k], ABTF_INTERPOLATION_NEAREST, &lookup), ABTF_STATUS_INVALID_ARGUMENT,
                      "abtf_lookup");
        CHECK(lookup.count == 0);
        EXPECT_STATUS(abtf_evaluate(m, 0.5f, 0.5f, light, bad[k], ABTF_INTERPOLATION_BILINEAR, rgb),
                      ABTF_STATUS_INVALID_ARGUMENT, "abtf_evaluate");
    }
    EXPECT_STATUS(abtf_evaluate(m, NAN, 0.5f, light, up, ABTF_INTERPOLATION_BILINEAR, rgb),
                  ABTF_STATUS_INVALID_ARGUMENT, "abtf_evaluate");
    AbtfFalloff too_strong = {2.0f, 1.0f};
    EXPECT_STATUS(abtf_evaluate_with_falloff(m, 0.5f, 0.5f, light, up, ABTF_INTERPOLATION_BILINEAR, &too_strong,
                                             rgb),
                  ABTF_STATUS_INVALID_ARGUMENT, "abtf_evaluate_with_falloff");
    EXPECT_MESSAGE_HAS("strength");

    /* Truncation: a 5-byte buffer gets the first 4 bytes ("abtf" of "abtf_evaluate_with_falloff: ...")
     * and a NUL; the return value is still the full length. */
    char five[5] = {'x', 'x', 'x', 'x', 'x'};
    size_t full = abtf_last_error_message(five, sizeof five);
    CHECK(full > 4 && full == strlen(last_error()));
    CHECK(memcmp(five, "abtf", 4) == 0 && five[4] == '\0');
    CHECK(abtf_last_error_message(NULL, 0) == full);
}

/* Files that cannot be opened, and a layer that fails its checksum. */
static void check_bad_files(const char *valid, const char *corrupt_layer, const char *corrupt_header,
                            const char *truncated) {
    AbtfMaterial *m = NULL;
    char missing[4096];
    snprintf(missing, sizeof missing, "%s.does-not-exist", valid);
    m = (AbtfMaterial *)&m;
    EXPECT_STATUS(abtf_open(missing, &m), ABTF_STATUS_IO, "abtf_open");
    EXPECT_MESSAGE_HAS("does-not-exist");
    CHECK(m == NULL);

    EXPECT_STATUS(abtf_open("\xff\xfe.abtf", &m), ABTF_STATUS_INVALID_ARGUMENT, "abtf_open");
    EXPECT_MESSAGE_HAS("UTF-8");

    AbtfStatus st = abtf_open(corrupt_header, &m);
    check_at(st == ABTF_STATUS_CHECKSUM || st == ABTF_STATUS_FORMAT, __LINE__,
             "a flipped header byte is ABTF_STATUS_CHECKSUM or ABTF_STATUS_FORMAT at open");
    CHECK(m == NULL && strlen(last_error()) > 0);
    abtf_close(m);

    EXPECT_STATUS(abtf_open(truncated, &m), ABTF_STATUS_FORMAT, "abtf_open");
    CHECK(m == NULL);

    AbtfLimits limits;
    abtf_default_limits(&limits);
    limits.max_dimension = 4; /* the fixture is 8 texels wide */
    EXPECT_STATUS(abtf_open_with_limits(valid, &limits, &m), ABTF_STATUS_LIMIT, "abtf_open_with_limits");
    EXPECT_MESSAGE_HAS("width 8");
    CHECK(m == NULL);
    abtf_default_limits(&limits);
    CHECK(limits.max_grid_nodes == 65536);
    limits.max_grid_nodes = 2; /* the fixture's grid has more nodes than that */
    EXPECT_STATUS(abtf_open_with_limits(valid, &limits, &m), ABTF_STATUS_LIMIT, "abtf_open_with_limits");
    EXPECT_MESSAGE_HAS("nodes (allowed 2)");
    CHECK(m == NULL);

    /* The layer table is intact, so the file opens; layer 4 mip 0 fails its checksum when read. */
    EXPECT_STATUS(abtf_open(corrupt_layer, &m), ABTF_STATUS_OK, "abtf_open");
    if (m == NULL) return;
    unsigned char buf[256];
    memset(buf, 0x5A, sizeof buf);
    EXPECT_STATUS(abtf_read_layer(m, 4, 0, buf, sizeof buf), ABTF_STATUS_CHECKSUM, "abtf_read_layer");
    EXPECT_MESSAGE_HAS("layer 4 mip 0");
    int zero = 1;
    for (size_t i = 0; i < sizeof buf; i++) zero &= buf[i] == 0;
    check_at(zero, __LINE__, "a layer that fails its checksum leaves the buffer zeroed");
    EXPECT_STATUS(abtf_read_layer(m, 3, 0, buf, sizeof buf), ABTF_STATUS_OK, "abtf_read_layer");
    /* Evaluation that needs layer 4 fails the same way, with zeros out. */
    float light[3], rgb[3] = {1, 1, 1};
    const float up[3] = {0.0f, 0.0f, 1.0f};
    direction(40.0, 150.0, light);
    EXPECT_STATUS(abtf_evaluate(m, 0.5f, 0.5f, light, up, ABTF_INTERPOLATION_BILINEAR, rgb), ABTF_STATUS_CHECKSUM,
                  "abtf_evaluate");
    CHECK(rgb[0] == 0 && rgb[1] == 0 && rgb[2] == 0);
    abtf_close(m);
}

static void check_status_names(void) {
    const char *names[] = {"ABTF_STATUS_OK", "ABTF_STATUS_NULL_ARGUMENT", "ABTF_STATUS_INVALID_ARGUMENT",
                           "ABTF_STATUS_IO", "ABTF_STATUS_FORMAT", "ABTF_STATUS_CHECKSUM",
                           "ABTF_STATUS_UNSUPPORTED", "ABTF_STATUS_LIMIT", "ABTF_STATUS_OUT_OF_MEMORY",
                           "ABTF_STATUS_PANIC"};
    for (uint32_t i = 0; i < 10; i++) CHECK(strcmp(abtf_status_name((AbtfStatus)i), names[i]) == 0);
    CHECK(ABTF_STATUS_PANIC == 9 && ABTF_STATUS_OUT_OF_MEMORY == 8 && ABTF_STATUS_OK == 0);
    uint32_t unknown = 77;
    CHECK(strcmp(abtf_status_name((AbtfStatus)unknown), "ABTF_STATUS_UNKNOWN") == 0);
}

/* Several threads evaluate the same material at once; each has its own last-error message. */
typedef struct {
    const AbtfMaterial *m;
    float expected[3];
    int index;
    int ok;
} Worker;

static void *worker(void *arg) {
    Worker *w = arg;
    float light[3], rgb[3];
    const float up[3] = {0.0f, 0.0f, 1.0f};
    direction(40.0, 150.0, light);
    w->ok = 1;
    for (int i = 0; i < 200; i++) {
        if (abtf_evaluate(w->m, 0.1f * i, 0.2f, light, up, ABTF_INTERPOLATION_BILINEAR, rgb) != ABTF_STATUS_OK ||
            rgb[0] != w->expected[0] || rgb[1] != w->expected[1] || rgb[2] != w->expected[2]) {
            w->ok = 0;
        }
    }
    /* A failure on this thread sets this thread's message only. */
    if (abtf_layer_size(w->m, 100u + (uint32_t)w->index, (size_t[]){0}) != ABTF_STATUS_INVALID_ARGUMENT) w->ok = 0;
    char msg[256], want[32];
    abtf_last_error_message(msg, sizeof msg);
    snprintf(want, sizeof want, "mip %d", 100 + w->index);
    if (strstr(msg, want) == NULL) w->ok = 0;
    return NULL;
}

static void check_threads(const AbtfMaterial *m) {
    enum { N = 4 };
    float light[3], expected[3];
    const float up[3] = {0.0f, 0.0f, 1.0f};
    direction(40.0, 150.0, light);
    abtf_evaluate(m, 0.0f, 0.2f, light, up, ABTF_INTERPOLATION_BILINEAR, expected);
    Worker w[N];
    pthread_t t[N];
    for (int i = 0; i < N; i++) {
        w[i].m = m;
        memcpy(w[i].expected, expected, sizeof expected);
        w[i].index = i;
        w[i].ok = 0;
        CHECK(pthread_create(&t[i], NULL, worker, &w[i]) == 0);
    }
    for (int i = 0; i < N; i++) {
        pthread_join(t[i], NULL);
        char what[64];
        snprintf(what, sizeof what, "thread %d: same results, its own error message", i);
        check_at(w[i].ok, __LINE__, what);
    }
}

/* Catmull-Rom (mode 2) through abtf_lookup_wide and abtf_evaluate, and a scene plan into exactly-sized
 * malloc'd buffers (AddressSanitizer watches their ends). */
static void check_catmull_rom_and_plan(const AbtfMaterial *m) {
    float light[3];
    const float up[3] = {0.0f, 0.0f, 1.0f};
    direction(40.0, 150.0, light);
    AbtfLookupWide w;
    EXPECT_STATUS(abtf_lookup_wide(m, light, ABTF_INTERPOLATION_CATMULL_ROM, &w), ABTF_STATUS_OK,
                  "abtf_lookup_wide");
    CHECK(w.rows == 4 && w.cols == 4);
    double rs = 0, cs = 0, lo[3] = {1e9, 1e9, 1e9}, hi[3] = {-1e9, -1e9, -1e9};
    for (int i = 0; i < 4; i++) {
        rs += w.row_weights[i];
        cs += w.col_weights[i];
    }
    CHECK(fabs(rs - 1.0) < 1e-5 && fabs(cs - 1.0) < 1e-5);
    for (int i = 0; i < 16; i++) {
        CHECK(w.nodes[i] < LAYER_COUNT);
        double c[3];
        layer_colour(w.nodes[i], c);
        for (int k = 0; k < 3; k++) {
            lo[k] = c[k] < lo[k] ? c[k] : lo[k];
            hi[k] = c[k] > hi[k] ? c[k] : hi[k];
        }
    }
    float rgb[3];
    EXPECT_STATUS(abtf_evaluate(m, 0.3f, 0.6f, light, up, ABTF_INTERPOLATION_CATMULL_ROM, rgb), ABTF_STATUS_OK,
                  "abtf_evaluate");
    for (int k = 0; k < 3; k++) CHECK(rgb[k] >= lo[k] - 1e-3 && rgb[k] <= hi[k] + 1e-3); /* RGBA16F rounding */
    AbtfLookup l4;
    EXPECT_STATUS(abtf_lookup(m, light, ABTF_INTERPOLATION_CATMULL_ROM, &l4), ABTF_STATUS_INVALID_ARGUMENT,
                  "abtf_lookup");
    EXPECT_MESSAGE_HAS("abtf_lookup_wide");

    AbtfSceneLight key = {ABTF_SCENE_LIGHT_KIND_KEY, 40.0f, 150.0f, 5.0f, {0.0f, 0.0f, 0.0f}};
    AbtfScene scene = {&key, 1, ABTF_INTERPOLATION_BILINEAR, 1, 1, 0.0f, {0}};
    AbtfPlanInfo info;
    EXPECT_STATUS(abtf_plan(m, &scene, NULL, 0, NULL, 0, &info), ABTF_STATUS_OK, "abtf_plan");
    CHECK(info.material_layer_count == LAYER_COUNT);
    CHECK(info.layer_count > 0 && info.layer_count < LAYER_COUNT);
    CHECK(info.bytes * LAYER_COUNT == info.full_bytes * info.layer_count);
    uint32_t *layers = malloc(sizeof(uint32_t) * info.layer_count);
    int32_t *remap = malloc(sizeof(int32_t) * info.material_layer_count);
    EXPECT_STATUS(abtf_plan(m, &scene, layers, info.layer_count, remap, info.material_layer_count, &info),
                  ABTF_STATUS_OK, "abtf_plan");
    for (uint32_t i = 0; i < info.layer_count; i++) CHECK(remap[layers[i]] == (int32_t)i);
    EXPECT_STATUS(abtf_plan(m, &scene, layers, info.layer_count - 1, NULL, 0, &info),
                  ABTF_STATUS_INVALID_ARGUMENT, "abtf_plan");
    for (uint32_t bit = 1; bit <= ABTF_KEYWORD_LAYER_REMAP; bit <<= 1)
        if (info.keywords & bit) CHECK(abtf_keyword_name(bit) != NULL);
    CHECK(strcmp(abtf_keyword_name(ABTF_KEYWORD_BILINEAR), "ABTF_BILINEAR") == 0);
    CHECK(abtf_keyword_name(3) == NULL);
    free(layers);
    free(remap);
}

/* abtf_sh_project: the L2 projection of the bilinear lookup, restated here by a midpoint quadrature of
 * expected_bilinear over the hemisphere (the fixture's layers are uniform colours, so every texel has
 * the same coefficients); stored as RGBA16F, value k = 3j + c in slice k / 4. */
static void check_sh_projection(const AbtfMaterial *m) {
    enum { W = 8, H = 4, SLICES = 7 };
    CHECK(ABTF_SH_SLICES == SLICES);
    static unsigned char buf[SLICES * W * H * 8];
    EXPECT_STATUS(abtf_sh_project(m, 0, buf, sizeof buf), ABTF_STATUS_OK, "abtf_sh_project");
    double want[9][3] = {{0}};
    const int NT = 360, NP = 720;
    for (int i = 0; i < NT; i++) {
        double t = (i + 0.5) * 90.0 / NT, tr = t * PI / 180.0;
        for (int j = 0; j < NP; j++) {
            double p = (j + 0.5) * 360.0 / NP, pr = p * PI / 180.0;
            double x = sin(tr) * cos(pr), y = sin(tr) * sin(pr), z = cos(tr);
            double basis[9] = {0.28209479177387814, 0.4886025119029199 * y, 0.4886025119029199 * z,
                               0.4886025119029199 * x, 1.0925484305920792 * x * y, 1.0925484305920792 * y * z,
                               0.31539156525252005 * (3.0 * z * z - 1.0), 1.0925484305920792 * x * z,
                               0.5462742152960396 * (x * x - y * y)};
            double dw = sin(tr) * (PI / 2.0 / NT) * (2.0 * PI / NP);
            Taps taps = expected_bilinear(t, p);
            double rgb[3] = {0, 0, 0};
            for (int k = 0; k < taps.count; k++) {
                double c[3];
                layer_colour(taps.layers[k], c);
                for (int ch = 0; ch < 3; ch++) rgb[ch] += taps.weights[k] * c[ch];
            }
            for (int b = 0; b < 9; b++)
                for (int ch = 0; ch < 3; ch++) want[b][ch] += dw * rgb[ch] * basis[b];
        }
    }
    double worst = 0.0;
    int uniform = 1;
    for (int k = 0; k < 27; k++) {
        int slice = k / 4, comp = k % 4;
        for (int texel = 0; texel < W * H; texel++) {
            double got = half_to_double(buf + ((size_t)slice * W * H + texel) * 8 + comp * 2);
            double e = fabs(got - want[k / 3][k % 3]);
            if (e > worst) worst = e;
            if (texel > 0 && got != half_to_double(buf + (size_t)slice * W * H * 8 + comp * 2)) uniform = 0;
        }
    }
    char what[160];
    snprintf(what, sizeof what, "abtf_sh_project: every coefficient within 2e-3 of the quadrature (worst %.2e)", worst);
    check_at(worst < 2e-3, __LINE__, what);
    CHECK(uniform);
    CHECK(half_to_double(buf + ((size_t)6 * W * H) * 8 + 6) == 0.0); /* slice 6 alpha */
    EXPECT_STATUS(abtf_sh_project(m, 0, buf, sizeof buf - 1), ABTF_STATUS_INVALID_ARGUMENT, "abtf_sh_project");
    EXPECT_MESSAGE_HAS("1792");
    EXPECT_STATUS(abtf_sh_project(m, 1, buf, sizeof buf), ABTF_STATUS_INVALID_ARGUMENT, "abtf_sh_project");
    EXPECT_MESSAGE_HAS("mip 1 is out of range");
    EXPECT_STATUS(abtf_sh_project(m, 0, NULL, sizeof buf), ABTF_STATUS_NULL_ARGUMENT, "abtf_sh_project");
    EXPECT_STATUS(abtf_sh_project(NULL, 0, buf, sizeof buf), ABTF_STATUS_NULL_ARGUMENT, "abtf_sh_project");
}

/* abtf_fit_begin … abtf_fit_free: the analytic fit on the library's thread. The fixture's layers are uniform
 * colours, so every texel has the same light stack and every map is one texel repeated; the job outlives
 * its material (closed before the wait, as an importer may); bad options fail at the start. */
static void check_fit(const char *path) {
    AbtfMaterial *m = NULL;
    EXPECT_STATUS(abtf_open(path, &m), ABTF_STATUS_OK, "abtf_open");
    if (m == NULL) return;
    AbtfFitOptions bad = {7, 0, 0};
    AbtfFit *job = (AbtfFit *)(uintptr_t)1;
    EXPECT_STATUS(abtf_fit_begin(m, &bad, &job), ABTF_STATUS_INVALID_ARGUMENT, "abtf_fit_begin");
    EXPECT_MESSAGE_HAS("not an AbtfFitModel");
    CHECK(job == NULL);
    AbtfFitOptions far_mip = {ABTF_FIT_MODEL_GGX, 1, 0};
    EXPECT_STATUS(abtf_fit_begin(m, &far_mip, &job), ABTF_STATUS_INVALID_ARGUMENT, "abtf_fit_begin");
    EXPECT_MESSAGE_HAS("mip 1 is out of range");
    AbtfFitOptions opts = {ABTF_FIT_MODEL_GGX_ANISO, 0, 4};
    EXPECT_STATUS(abtf_fit_begin(m, &opts, &job), ABTF_STATUS_OK, "abtf_fit_begin");
    abtf_close(m);
    if (job == NULL) return;
    EXPECT_STATUS(abtf_fit_wait(job), ABTF_STATUS_OK, "abtf_fit_wait");
    AbtfFitProgress p;
    EXPECT_STATUS(abtf_fit_progress(job, &p), ABTF_STATUS_OK, "abtf_fit_progress");
    CHECK(p.finished == 1);
    CHECK(p.nodes_read == THETA_COUNT * PHI_COUNT && p.node_count == THETA_COUNT * PHI_COUNT);
    CHECK(p.texels_fitted == 8 && p.texel_count == 8);
    AbtfFitInfo info;
    EXPECT_STATUS(abtf_fit_get_info(job, &info), ABTF_STATUS_OK, "abtf_fit_get_info");
    /* 8 x 4 with at most 4 texels a side: box-filtered by 2. */
    CHECK(info.width == 4 && info.height == 2);
    CHECK(info.model == ABTF_FIT_MODEL_GGX_ANISO && info.model_changed == 0);
    CHECK(info.directions == THETA_COUNT * PHI_COUNT);
    CHECK(info.psnr_db > 10.0 && info.specular_color_factor >= 1.0 && info.residual_scale > 0.0);
    unsigned char map[4 * 2 * 4];
    for (uint32_t k = 0; k <= ABTF_FIT_MAP_HDRP_ANISOTROPY; k++) {
        memset(map, 0xAB, sizeof map);
        EXPECT_STATUS(abtf_fit_read_map(job, k, map, sizeof map), ABTF_STATUS_OK, "abtf_fit_read_map");
        int same = 1;
        for (int t = 1; t < 8; t++) same &= memcmp(map, map + 4 * t, 4) == 0;
        CHECK(same);
        if (k == ABTF_FIT_MAP_NORMAL) CHECK(map[2] >= 128 && map[3] == 255); /* z > 0, A = 1 */
    }
    EXPECT_STATUS(abtf_fit_read_map(job, ABTF_FIT_MAP_NORMAL, map, sizeof map - 1), ABTF_STATUS_INVALID_ARGUMENT,
                  "abtf_fit_read_map");
    EXPECT_MESSAGE_HAS("need 32");
    EXPECT_STATUS(abtf_fit_read_map(job, 13, map, sizeof map), ABTF_STATUS_INVALID_ARGUMENT, "abtf_fit_read_map");
    EXPECT_STATUS(abtf_fit_read_map(job, 0, NULL, sizeof map), ABTF_STATUS_NULL_ARGUMENT, "abtf_fit_read_map");
    EXPECT_STATUS(abtf_fit_wait(NULL), ABTF_STATUS_NULL_ARGUMENT, "abtf_fit_wait");
    abtf_fit_free(job);
    abtf_fit_free(NULL);
}

/* FORMAT.md § 14's Wang layout, written from the text: lowbias32, the edge colours, the atlas index. */
static uint32_t lowbias32(uint32_t h) {
    h ^= h >> 16;
    h *= 0x7feb352du;
    h ^= h >> 15;
    h *= 0x846ca68bu;
    h ^= h >> 16;
    return h;
}

static uint32_t edge_colour(int32_t x, int32_t y, uint32_t axis, uint32_t seed) {
    return lowbias32(lowbias32(lowbias32(seed ^ (axis * 0x9e3779b9u)) ^ (uint32_t)y) ^ (uint32_t)x) >> 31;
}

static void check_tiling(const AbtfMaterial *m) {
    AbtfTilingInfo t;
    EXPECT_STATUS(abtf_get_tiling(m, &t), ABTF_STATUS_OK, "abtf_get_tiling");
    CHECK(t.method == ABTF_TILING_REPEAT && t.atlas_tiles == 1 && t.tile_width == 8 && t.tile_height == 4);
    EXPECT_STATUS(abtf_get_tiling(m, NULL), ABTF_STATUS_NULL_ARGUMENT, "abtf_get_tiling");
    EXPECT_STATUS(abtf_get_tiling(NULL, &t), ABTF_STATUS_NULL_ARGUMENT, "abtf_get_tiling");
    int same = 0, total = 0;
    const uint32_t seeds[3] = {0u, 7u, 0xdeadbeefu};
    for (int s = 0; s < 3; s++) {
        for (int i = -40; i < 40; i++) {
            float p[2] = {(float)i * 0.37f + 0.01f, (float)(i * i % 23) - 11.5f};
            float uv[2];
            EXPECT_STATUS(abtf_wang_atlas_uv(p, seeds[s], uv), ABTF_STATUS_OK, "abtf_wang_atlas_uv");
            float cx = floorf(p[0]), cy = floorf(p[1]);
            int32_t x = (int32_t)cx, y = (int32_t)cy;
            uint32_t w = edge_colour(x, y, 0, seeds[s]), e = edge_colour(x + 1, y, 0, seeds[s]);
            uint32_t so = edge_colour(x, y, 1, seeds[s]), n = edge_colour(x, y + 1, 1, seeds[s]);
            float col = (float)(2u * w + (w ^ e)), row = (float)(2u * so + (so ^ n));
            float want[2] = {(col + (p[0] - cx)) * 0.25f, (row + (p[1] - cy)) * 0.25f};
            same += memcmp(want, uv, sizeof want) == 0;
            total++;
        }
    }
    char what[120];
    snprintf(what, sizeof what, "abtf_wang_atlas_uv is FORMAT.md § 14 bit for bit (%d of %d)", same, total);
    check_at(same == total, __LINE__, what);
    float p[2] = {0.5f, 0.5f}, uv[2];
    EXPECT_STATUS(abtf_wang_atlas_uv(NULL, 0, uv), ABTF_STATUS_NULL_ARGUMENT, "abtf_wang_atlas_uv");
    EXPECT_STATUS(abtf_wang_atlas_uv(p, 0, NULL), ABTF_STATUS_NULL_ARGUMENT, "abtf_wang_atlas_uv");
}

int main(int argc, char **argv) {
    if (argc != 6) {
        fprintf(stderr, "usage: %s VALID LZ4_MIPS CORRUPT_LAYER CORRUPT_HEADER TRUNCATED\n", argv[0]);
        return 2;
    }
    const char *valid = argv[1], *lz4_mips = argv[2], *corrupt_layer = argv[3], *corrupt_header = argv[4],
               *truncated = argv[5];

    uint32_t abi = abtf_abi_version();
    printf("abtf_abi_version() = %u\n", abi);
    CHECK(abi == 2 && abi == ABTF_ABI_VERSION);
    check_status_names();

    AbtfMaterial *m = NULL;
    EXPECT_STATUS(abtf_open(valid, &m), ABTF_STATUS_OK, "abtf_open");
    if (m != NULL) {
        check_info(m, 1, 256);
        check_angles(m);
        check_layers(m, 1);
        check_evaluation(m);
        check_metadata(m);
        check_null_arguments(m, valid);
        check_invalid_arguments(m);
        check_threads(m);
        check_catmull_rom_and_plan(m);
        check_decode_cache_budget(m);
        check_sh_projection(m);
        check_tiling(m);
        abtf_close(m);
        check_fit(valid);
    }

    /* Same material, LZ4-compressed with mips 8x4, 4x2, 2x1, 1x1: (32 + 8 + 2 + 1) texels x 8 bytes. */
    AbtfLimits limits;
    EXPECT_STATUS(abtf_default_limits(&limits), ABTF_STATUS_OK, "abtf_default_limits");
    m = NULL;
    EXPECT_STATUS(abtf_open_with_limits(lz4_mips, &limits, &m), ABTF_STATUS_OK, "abtf_open_with_limits");
    if (m != NULL) {
        check_info(m, 4, 43 * 8);
        check_layers(m, 4);
        check_evaluation(m);
        abtf_close(m);
    }

    check_bad_files(valid, corrupt_layer, corrupt_header, truncated);

    printf("%d passed, %d failed\n", passed, failed);
    return failed == 0 ? 0 : 1;
}
