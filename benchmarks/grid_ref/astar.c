/* Reference for benchmarks/grid.py: the same A-star and Dijkstra as planarmp/planners/grid.py, in C.
 * Indexed binary heap with decrease-key; each slot holds its cell and key (f, h), ordered by
 * (f, h, cell index); 8- or 4-connected, diagonal cost sqrt(2), no corner cutting; work
 * buffers reused between searches via a stamp; each cell's cost, parent and stamp in one 16-byte
 * record (planarmp/grid/_order.py's CELL; the stamp is -cur once the cell is closed). */
#include <math.h>
#include <stdint.h>

static double heur(int kind, int64_t r, int64_t c, int64_t gr, int64_t gc) {
    int64_t dr = r > gr ? r - gr : gr - r, dc = c > gc ? c - gc : gc - c;
    if (kind == 1) return (double)(dr + dc);
    if (kind == 2) return sqrt((double)(dr * dr + dc * dc));
    if (kind == 3) { int64_t lo = dr < dc ? dr : dc, hi = dr < dc ? dc : dr; return hi + (1.4142135623730951 - 1.0) * lo; }
    return 0.0;
}

typedef struct { double g; int32_t parent; int32_t stamp; } cell;

static inline int before(double fa, double ha, int64_t a, double fb, double hb, int64_t b) {
    return fa < fb || (fa == fb && (ha < hb || (ha == hb && a < b)));
}

/* returns expansions (negative if the goal was not reached); cost in *cost */
int64_t astar(const uint8_t *blocked, int64_t H, int64_t W, int64_t s, int64_t g, int kind, int conn8,
              cell *S, int64_t cur, int64_t *heap, double *hf, double *hh, int64_t *pos, double *cost) {
    int64_t gr = g / W, gc = g % W, n = 1, exp = 0;
    int nm = conn8 ? 8 : 4;
    double hs = heur(kind, s / W, s % W, gr, gc);
    S[s].stamp = (int32_t)cur; S[s].g = 0.0; S[s].parent = -1;
    heap[0] = s; hf[0] = hs; hh[0] = hs; pos[s] = 0;
    while (n > 0) {
        int64_t u = heap[0];
        n--;
        if (n > 0) {
            int64_t x = heap[n], i = 0;
            double fx = hf[n], hx = hh[n];
            for (;;) {
                int64_t c = 2 * i + 1;
                if (c >= n) break;
                if (c + 1 < n && before(hf[c + 1], hh[c + 1], heap[c + 1], hf[c], hh[c], heap[c])) c++;
                if (before(hf[c], hh[c], heap[c], fx, hx, x)) {
                    heap[i] = heap[c]; hf[i] = hf[c]; hh[i] = hh[c]; pos[heap[i]] = i; i = c;
                } else break;
            }
            heap[i] = x; hf[i] = fx; hh[i] = hx; pos[x] = i;
        }
        pos[u] = -1; S[u].stamp = (int32_t)-cur; exp++;
        if (u == g) { *cost = S[g].g; return exp; }
        int64_t ur = u / W, uc = u % W;
        double gu = S[u].g;
        for (int k = 0; k < nm; k++) {
            static const int dr8[8] = {-1, 1, 0, 0, -1, -1, 1, 1}, dc8[8] = {0, 0, -1, 1, -1, 1, -1, 1};
            int64_t vr = ur + dr8[k], vc = uc + dc8[k], i;
            if (vr < 0 || vr >= H || vc < 0 || vc >= W) continue;
            int64_t v = vr * W + vc;
            if (blocked[v]) continue;
            double w = 1.0, hv;
            if (k >= 4) {
                if (blocked[ur * W + vc] || blocked[vr * W + uc]) continue;
                w = 1.4142135623730951;
            }
            double ng = gu + w;
            int32_t st = S[v].stamp;
            if (st != cur && st != -cur) {
                S[v].stamp = (int32_t)cur; S[v].g = ng; S[v].parent = (int32_t)u; hv = heur(kind, vr, vc, gr, gc);
                i = n++;
            } else if (ng < S[v].g) {
                S[v].g = ng; S[v].parent = (int32_t)u; hv = heur(kind, vr, vc, gr, gc);
                if (st == -cur) { S[v].stamp = (int32_t)cur; i = n++; } else i = pos[v];
            } else continue;
            double fv = ng + hv;
            while (i > 0) {
                int64_t p = (i - 1) >> 1;
                if (before(fv, hv, v, hf[p], hh[p], heap[p])) {
                    heap[i] = heap[p]; hf[i] = hf[p]; hh[i] = hh[p]; pos[heap[i]] = i; i = p;
                } else break;
            }
            heap[i] = v; hf[i] = fv; hh[i] = hv; pos[v] = i;
        }
    }
    *cost = INFINITY;
    return -exp;
}
