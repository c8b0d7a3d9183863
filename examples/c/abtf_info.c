/* A minimal host of the ABTF C ABI: prints what a file holds and the material's value for a few lights.
 *
 *   cc -std=c11 -Wall -Wextra -I native/include examples/c/abtf_info.c -L target/debug -labtf \
 *      -Wl,-rpath,$PWD/target/debug -o abtf_info
 *   ./abtf_info material.abtf
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "abtf.h"

static int fail(const char *what, AbtfStatus status) {
    char message[512];
    abtf_last_error_message(message, sizeof message);
    fprintf(stderr, "%s failed: %s: %s\n", what, abtf_status_name(status), message);
    return 1;
}

/* A unit light vector from (θ, φ) in degrees, tangent space. */
static void direction(float theta_deg, float phi_deg, float out[3]) {
    const float rad = 3.14159265f / 180.0f;
    out[0] = sinf(theta_deg * rad) * cosf(phi_deg * rad);
    out[1] = sinf(theta_deg * rad) * sinf(phi_deg * rad);
    out[2] = cosf(theta_deg * rad);
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s MATERIAL.abtf\n", argv[0]);
        return 2;
    }
    AbtfMaterial *material = NULL;
    AbtfStatus status = abtf_open(argv[1], &material);
    if (status != ABTF_STATUS_OK) return fail("abtf_open", status);

    AbtfInfo info;
    status = abtf_get_info(material, &info);
    if (status != ABTF_STATUS_OK) return fail("abtf_get_info", status);
    printf("%u x %u texels, %u mips, %u theta x %u phi (+1 pole layer = %u layers), %.1f x %.1f mm\n",
           info.width, info.height, info.mip_count, info.theta_count, info.phi_count, info.layer_count,
           info.size_mm[0], info.size_mm[1]);

    float *theta = malloc(sizeof(float) * info.theta_count);
    float *phi = malloc(sizeof(float) * info.phi_count);
    status = abtf_get_angles(material, theta, info.theta_count, phi, info.phi_count);
    if (status != ABTF_STATUS_OK) return fail("abtf_get_angles", status);
    printf("theta (deg):");
    for (uint32_t i = 0; i < info.theta_count; i++) printf(" %g", theta[i]);
    printf("\nphi (deg):");
    for (uint32_t i = 0; i < info.phi_count; i++) printf(" %g", phi[i]);
    printf("\n");
    free(theta);
    free(phi);

    const float lights[][2] = {{0, 0}, {30, 45}, {60, 200}, {89, 10}};
    const float view[3] = {0, 0, 1};
    for (size_t i = 0; i < sizeof lights / sizeof lights[0]; i++) {
        float light[3], rgb[3];
        AbtfLookup lookup;
        direction(lights[i][0], lights[i][1], light);
        status = abtf_lookup(material, light, ABTF_INTERPOLATION_BILINEAR, &lookup);
        if (status != ABTF_STATUS_OK) return fail("abtf_lookup", status);
        status = abtf_evaluate(material, 0.5f, 0.5f, light, view, ABTF_INTERPOLATION_BILINEAR, rgb);
        if (status != ABTF_STATUS_OK) return fail("abtf_evaluate", status);
        printf("light theta %4.1f phi %5.1f: %u taps, centre texel linear RGB %.4f %.4f %.4f\n",
               lights[i][0], lights[i][1], lookup.count, rgb[0], rgb[1], rgb[2]);
    }
    abtf_close(material);
    return 0;
}
