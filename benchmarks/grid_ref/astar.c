/* Reference for benchmarks/grid.py: the same A-star and Dijkstra as planarmp/planners/grid.py, in C.
 * Indexed binary heap with decrease-key; each slot holds its cell and key (f, h) in one struct, ordered by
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
typedef struct { double f, h; int64_t v; } slot;  /* planarmp/grid/_order.py's OPEN */

static inline int before(double fa, double ha, int64_t a, double fb, double hb, int64_t b) {
    return fa < fb || (fa == fb && (ha < hb || (ha == hb && a < b)));
}

/* returns expansions (negative if the goal was not reached); cost in *cost */
int64_t astar(const uint8_t *blocked, int64_t H, int64_t W, int64_t s, int64_t g, int kind, int conn8,
              cell *S, int64_t cur, slot *hp, int64_t *pos, double *cost) {
    int64_t gr = g / W, gc = g % W, n = 1, exp = 0;
    int nm = conn8 ? 8 : 4;
    double hs = heur(kind, s / W, s % W, gr, gc);
    S[s].stamp = (int32_t)cur; S[s].g = 0.0; S[s].parent = -1;
    hp[0].v = s; hp[0].f = hs; hp[0].h = hs; pos[s] = 0;
    while (n > 0) {
        int64_t u = hp[0].v;
        n--;
        if (n > 0) {
            int64_t x = hp[n].v, i = 0;
            double fx = hp[n].f, hx = hp[n].h;
            for (;;) {
                int64_t c = 2 * i + 1;
                if (c >= n) break;
                if (c + 1 < n && before(hp[c + 1].f, hp[c + 1].h, hp[c + 1].v, hp[c].f, hp[c].h, hp[c].v)) c++;
                if (before(hp[c].f, hp[c].h, hp[c].v, fx, hx, x)) {
                    hp[i] = hp[c]; pos[hp[i].v] = i; i = c;
                } else break;
            }
            hp[i].v = x; hp[i].f = fx; hp[i].h = hx; pos[x] = i;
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
                if (before(fv, hv, v, hp[p].f, hp[p].h, hp[p].v)) {
                    hp[i] = hp[p]; pos[hp[i].v] = i; i = p;
                } else break;
            }
            hp[i].v = v; hp[i].f = fv; hp[i].h = hv; pos[v] = i;
        }
    }
    *cost = INFINITY;
    return -exp;
}
