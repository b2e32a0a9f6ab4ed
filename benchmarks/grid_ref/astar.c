/* Reference for benchmarks/grid.py: the same A-star and Dijkstra as planarmp/planners/grid.py, in C.
 * Indexed binary heap with decrease-key keyed on (f, h, index); 8- or 4-connected, diagonal
 * cost sqrt(2), no corner cutting; work buffers reused between searches via a stamp. */
#include <math.h>
#include <stdint.h>

static int less(int64_t a, int64_t b, const double *f, const double *h) {
    if (f[a] != f[b]) return f[a] < f[b];
    if (h[a] != h[b]) return h[a] < h[b];
    return a < b;
}

static void sift_up(int64_t *heap, int64_t *pos, int64_t i, const double *f, const double *h) {
    int64_t x = heap[i];
    while (i > 0) {
        int64_t p = (i - 1) >> 1, y = heap[p];
        if (less(x, y, f, h)) { heap[i] = y; pos[y] = i; i = p; } else break;
    }
    heap[i] = x; pos[x] = i;
}

static void sift_down(int64_t *heap, int64_t *pos, int64_t i, int64_t n, const double *f, const double *h) {
    int64_t x = heap[i];
    for (;;) {
        int64_t c = 2 * i + 1;
        if (c >= n) break;
        if (c + 1 < n && less(heap[c + 1], heap[c], f, h)) c++;
        if (less(heap[c], x, f, h)) { heap[i] = heap[c]; pos[heap[i]] = i; i = c; } else break;
    }
    heap[i] = x; pos[x] = i;
}

static double heur(int kind, int64_t r, int64_t c, int64_t gr, int64_t gc) {
    int64_t dr = r > gr ? r - gr : gr - r, dc = c > gc ? c - gc : gc - c;
    if (kind == 1) return (double)(dr + dc);
    if (kind == 2) return sqrt((double)(dr * dr + dc * dc));
    if (kind == 3) { int64_t lo = dr < dc ? dr : dc, hi = dr < dc ? dc : dr; return hi + (1.4142135623730951 - 1.0) * lo; }
    return 0.0;
}

/* returns expansions (negative if the goal was not reached); cost in *cost */
int64_t astar(const uint8_t *blocked, int64_t H, int64_t W, int64_t s, int64_t g, int kind, int conn8,
              int64_t *stamp, int64_t cur, double *gcost, double *f, double *h, int64_t *parent,
              uint8_t *closed, int64_t *heap, int64_t *pos, double *cost) {
    static const int dr8[8] = {-1, 1, 0, 0, -1, -1, 1, 1}, dc8[8] = {0, 0, -1, 1, -1, 1, -1, 1};
    int64_t gr = g / W, gc = g % W, n = 1, exp = 0;
    int nm = conn8 ? 8 : 4;
    stamp[s] = cur; gcost[s] = 0.0; h[s] = heur(kind, s / W, s % W, gr, gc); f[s] = h[s];
    parent[s] = -1; closed[s] = 0; heap[0] = s; pos[s] = 0;
    while (n > 0) {
        int64_t u = heap[0];
        n--;
        if (n > 0) { heap[0] = heap[n]; pos[heap[0]] = 0; sift_down(heap, pos, 0, n, f, h); }
        pos[u] = -1; closed[u] = 1; exp++;
        if (u == g) { *cost = gcost[g]; return exp; }
        int64_t ur = u / W, uc = u % W;
        for (int k = 0; k < nm; k++) {
            int64_t vr = ur + dr8[k], vc = uc + dc8[k];
            if (vr < 0 || vr >= H || vc < 0 || vc >= W) continue;
            int64_t v = vr * W + vc;
            if (blocked[v]) continue;
            double w = 1.0;
            if (k >= 4) {
                if (blocked[ur * W + vc] || blocked[vr * W + uc]) continue;
                w = 1.4142135623730951;
            }
            double ng = gcost[u] + w;
            if (stamp[v] != cur) {
                stamp[v] = cur; closed[v] = 0; gcost[v] = ng; h[v] = heur(kind, vr, vc, gr, gc);
                f[v] = ng + h[v]; parent[v] = u; heap[n] = v; pos[v] = n; n++; sift_up(heap, pos, n - 1, f, h);
            } else if (ng < gcost[v]) {
                gcost[v] = ng; f[v] = ng + h[v]; parent[v] = u;
                if (closed[v]) { closed[v] = 0; heap[n] = v; pos[v] = n; n++; sift_up(heap, pos, n - 1, f, h); }
                else sift_up(heap, pos, pos[v], f, h);
            }
        }
    }
    *cost = INFINITY;
    return -exp;
}
