#!/usr/bin/env bash
# fusenetwork.sh -- fetch and build the published peer code "FuseNetwork"
# (A. Shekhawat, S. Zapperi, J. P. Sethna, PRL 110, 185505 (2013)):
# random fuse networks on a diamond lattice, bus bars top/bottom, periodic
# laterally, solved with CHOLMOD and one rank-1 Cholesky downdate per break.
#
# This is a comparison helper only. It is NOT part of the thermofrac build,
# its tests or CI, and nothing in the project calls it.
#
# Usage:  scripts/fusenetwork.sh [TARGET_DIR]        (default /tmp/fusenetwork)
#   FUSENETWORK_URL     git URL to clone   (default the public GitHub repo)
#   FUSENETWORK_MIRROR  local clone or bare git dir, used if the URL fails
#   FUSENETWORK_REF     commit to check out (default the pinned one below)
#   RNGSTREAMS_DIR      dir holding L'Ecuyer's RngStream.c/.h to use instead
#                       of the built-in MRG32k3a shim (see below)
# Prints the absolute path of the executable (dia1P) on stdout as last line.
#
# What it changes in the peer, all at build time, none in its sources:
#   * the Makefile links -lrngstreams (L'Ecuyer's RngStreams, not packaged in
#     Debian); we compile a small re-implementation of the 4 calls the solver
#     uses (SetPackageSeed, CreateStream, RandU01, DeleteStream) -- same
#     MRG32k3a generator, same streams, so seeds give the same thresholds;
#   * dia1P.h defines the global `pD` in a header: needs -fcommon (gcc>=10);
#   * only -lcholmod -lm are linked (Debian's libsuitesparse-dev).
#
# Running (from a work dir; input file format, one item per line, each line
# ending in a comment: after a file name the reader skips whitespace, newlines
# included, and takes the rest of that line as the comment -- without one it
# swallows the next line):
#   64            # L: lattice is L x L bonds (L even), N(N-1)/2 unknowns
#   1             # number of samples
#   0 1.0 0       # thresholds: 0 = U^(1/b) (b=1: uniform on (0,1]),
#                 #             1 = Weibull, modulus b; 3rd number unused
#   0             # diag mode (0 silent; 1/2/3 more; 1-3 reject Weibull)
#   1 dia1P.log   # diag output: 0 stdout, 1 the named file
#   dia1P.dat     # output file
#   1 seed.txt    # seeds: 1 = read 6 ints from file, 0 = from time()
# then  `dia1P run.inp`. Output: per broken bond "i j V I s" (V, I: applied
# voltage and total current per unit length at which it breaks), each
# sample ends with a "0 0 0 0 0" line. Fatal errors exit with status 0 and
# are only written to the diag output: check it.
set -euo pipefail

TARGET=${1:-/tmp/fusenetwork}
URL=${FUSENETWORK_URL:-https://github.com/ashivni/FuseNetwork.git}
MIRROR=${FUSENETWORK_MIRROR:-}
REF=${FUSENETWORK_REF:-2e849b1cf04ab398844a1a162b313950a665b5bd}
SRC="$TARGET/src"

log() { echo "fusenetwork.sh: $*" >&2; }

# 1. source
mkdir -p "$TARGET"
if [ ! -d "$SRC/.git" ]; then
  rm -rf "$SRC"
  if GIT_TERMINAL_PROMPT=0 timeout 120 git clone -q "$URL" "$SRC" 2>/dev/null; then
    log "cloned $URL"
  elif [ -n "$MIRROR" ] && git clone -q "$MIRROR" "$SRC"; then
    log "cloned local mirror $MIRROR"
  else
    log "cannot clone $URL${MIRROR:+ nor $MIRROR}"; exit 1
  fi
fi
git -C "$SRC" -c advice.detachedHead=false checkout -q "$REF"
log "peer at $(git -C "$SRC" rev-parse HEAD)"

# 2. CHOLMOD
CHOLMOD_INC=""
for d in /usr/include/suitesparse /usr/include /usr/local/include; do
  if [ -f "$d/cholmod.h" ]; then CHOLMOD_INC=$d; break; fi
done
if [ -z "$CHOLMOD_INC" ]; then
  if [ "$(id -u)" = 0 ]; then
    log "installing libsuitesparse-dev"
    apt-get update -qq >&2
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libsuitesparse-dev >&2
    CHOLMOD_INC=/usr/include/suitesparse
  else
    log "cholmod.h not found; install libsuitesparse-dev (as root)"; exit 1
  fi
fi

# 3. RngStreams
BUILD="$TARGET/build"
mkdir -p "$BUILD/obj"
if [ -n "${RNGSTREAMS_DIR:-}" ]; then
  cp "$RNGSTREAMS_DIR/RngStream.c" "$RNGSTREAMS_DIR/RngStream.h" "$BUILD/"
  log "using RngStreams from $RNGSTREAMS_DIR"
else
cat > "$BUILD/RngStream.h" <<'EOF'
/* Minimal MRG32k3a stream generator with the RngStreams calling convention
   (only what FuseNetwork's solver uses). Written for fusenetwork.sh. */
#ifndef RNGSTREAM_SHIM_H
#define RNGSTREAM_SHIM_H
typedef struct RngStream_InfoState *RngStream;
struct RngStream_InfoState { unsigned long long s[6]; };
int RngStream_SetPackageSeed(unsigned long seed[6]);
RngStream RngStream_CreateStream(const char name[]);
void RngStream_DeleteStream(RngStream *g);
double RngStream_RandU01(RngStream g);
#endif
EOF
cat > "$BUILD/RngStream.c" <<'EOF'
/* MRG32k3a (L'Ecuyer 1999): x_n = (1403580 x_{n-2} - 810728 x_{n-3}) mod m1,
   y_n = (527612 y_{n-1} - 1370589 y_{n-3}) mod m2, u = ((x-y) mod m1)/(m1+1).
   Stream k starts at the package seed advanced by k * 2^127 steps. */
#include <stdio.h>
#include <stdlib.h>
#include "RngStream.h"
typedef unsigned long long u64;
static const u64 M1 = 4294967087ULL, M2 = 4294944443ULL;
static u64 next_seed[6] = {12345, 12345, 12345, 12345, 12345, 12345};

static u64 mulmod(u64 a, u64 b, u64 m) { return (u64)(((unsigned __int128)a * b) % m); }
static void matmul(u64 A[3][3], u64 B[3][3], u64 C[3][3], u64 m) {
  u64 T[3][3]; int i, j, k;
  for (i = 0; i < 3; i++) for (j = 0; j < 3; j++) {
    u64 acc = 0;
    for (k = 0; k < 3; k++) acc = (acc + mulmod(A[i][k], B[k][j], m)) % m;
    T[i][j] = acc;
  }
  for (i = 0; i < 3; i++) for (j = 0; j < 3; j++) C[i][j] = T[i][j];
}
/* advance 3-vector v by A^(2^e) */
static void jump(u64 A[3][3], u64 *v, u64 m, int e) {
  u64 B[3][3], w[3]; int i, k;
  for (i = 0; i < 9; i++) B[i / 3][i % 3] = A[i / 3][i % 3];
  for (i = 0; i < e; i++) matmul(B, B, B, m);
  for (i = 0; i < 3; i++) { w[i] = 0; for (k = 0; k < 3; k++) w[i] = (w[i] + mulmod(B[i][k], v[k], m)) % m; }
  for (i = 0; i < 3; i++) v[i] = w[i];
}
int RngStream_SetPackageSeed(unsigned long seed[6]) {
  int i;
  for (i = 0; i < 3; i++) if (seed[i] >= M1) return -1;
  for (i = 3; i < 6; i++) if (seed[i] >= M2) return -1;
  if (!(seed[0] | seed[1] | seed[2]) || !(seed[3] | seed[4] | seed[5])) return -1;
  for (i = 0; i < 6; i++) next_seed[i] = seed[i];
  return 0;
}
RngStream RngStream_CreateStream(const char name[]) {
  u64 A1[3][3] = {{0, 1, 0}, {0, 0, 1}, {M1 - 810728, 1403580, 0}};
  u64 A2[3][3] = {{0, 1, 0}, {0, 0, 1}, {M2 - 1370589, 0, 527612}};
  RngStream g = malloc(sizeof *g); int i;
  (void)name;
  if (!g) { fprintf(stderr, "RngStream: out of memory\n"); exit(1); }
  for (i = 0; i < 6; i++) g->s[i] = next_seed[i];
  jump(A1, next_seed, M1, 127);
  jump(A2, next_seed + 3, M2, 127);
  return g;
}
void RngStream_DeleteStream(RngStream *g) { if (g && *g) { free(*g); *g = NULL; } }
double RngStream_RandU01(RngStream g) {
  u64 *s = g->s;
  u64 x = (mulmod(1403580, s[1], M1) + mulmod(M1 - 810728, s[0], M1)) % M1;
  u64 y = (mulmod(527612, s[5], M2) + mulmod(M2 - 1370589, s[3], M2)) % M2;
  s[0] = s[1]; s[1] = s[2]; s[2] = x;
  s[3] = s[4]; s[4] = s[5]; s[5] = y;
  return (double)(x > y ? x - y : x + M1 - y) * 2.328306549295727688e-10;
}
EOF
fi

# 4. build (the peer's own Makefile, with flags overridden)
PEER="$SRC/FuseNetwork/1Periodic/src"
CFLAGS="-O2 -fcommon -std=gnu99 -w -I$SRC/FuseNetwork/1Periodic/include -I$BUILD -I$CHOLMOD_INC"
gcc $CFLAGS -c -o "$BUILD/obj/RngStream.o" "$BUILD/RngStream.c"
make -s -C "$PEER" ODIR="$BUILD/obj" CFLAGS="$CFLAGS" \
  LIBS="$BUILD/obj/RngStream.o -lcholmod -lm" dia1P >&2
mv -f "$PEER/dia1P" "$BUILD/dia1P"
echo "$BUILD/dia1P"
