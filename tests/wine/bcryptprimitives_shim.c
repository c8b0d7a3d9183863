/*
 * A stand-in bcryptprimitives.dll for running the Windows build under Wine 8.0 (Debian 12), which lacks
 * that DLL. Rust's standard library (1.78+) on Windows draws its random seeds from
 * bcryptprimitives!ProcessPrng, present on every Windows 10+ system; here it forwards to bcrypt's
 * system RNG, which Wine has. Test-only: it is never shipped in the Unity package.
 */
#include <windows.h>
#include <bcrypt.h>

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T len) {
    while (len > 0) {
        ULONG chunk = len > 0x40000000u ? 0x40000000u : (ULONG)len;
        if (!BCRYPT_SUCCESS(BCryptGenRandom(NULL, data, chunk, BCRYPT_USE_SYSTEM_PREFERRED_RNG))) return FALSE;
        data += chunk;
        len -= chunk;
    }
    return TRUE;
}
