/* What CHOLMOD itself could save per event, beyond what scikit-sparse 0.4 exposes.
 *
 * Reads A.mtx (the free-DOF stiffness of the reference bending lattice, lower triangle)
 * and C.txt (the three mode columns of one beam: row, column, value), factorises A as a
 * simplicial LDL' (as the fracture solver does) and times, best of 25 in a tight loop:
 *
 *   - a full solve of one and of three dense columns (what scikit-sparse's solve_A does);
 *   - the same with the right-hand sides known to be local: the forward solve L\(P b)
 *     restricted to the reach of b (cholmod_solve2 with Bset), then D L' dense, then P';
 *   - a rank-3 update and downdate of the factor (cholmod_updown).
 *
 * Built and run by benchmarks/cholmod_sparse_rhs.py.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "cholmod.h"

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

#define REPEAT 25
#define BEST(result, statement)                                  \
    do {                                                         \
        result = 1e9;                                            \
        for (int r_ = 0; r_ < REPEAT; r_++) {                    \
            double t_ = now();                                   \
            statement;                                           \
            double d_ = now() - t_;                              \
            if (d_ < result) result = d_;                        \
        }                                                        \
    } while (0)

static int by_row(const void *a, const void *b) { return *(const int *)a - *(const int *)b; }

int main(void) {
    cholmod_common c;
    cholmod_start(&c);
    c.supernodal = CHOLMOD_SIMPLICIAL;
    c.final_ll = 0;
    FILE *f = fopen("A.mtx", "r");
    if (!f) { fprintf(stderr, "A.mtx: not found\n"); return 2; }
    cholmod_sparse *A = cholmod_read_sparse(f, &c);
    fclose(f);
    int n = (int)A->nrow;
    cholmod_factor *L = cholmod_analyze(A, &c);
    cholmod_factorize(A, L, &c);
    int ci[64], cj[64], nc = 0;
    double cv[64];
    f = fopen("C.txt", "r");
    if (!f) { fprintf(stderr, "C.txt: not found\n"); return 2; }
    while (nc < 64 && fscanf(f, "%d %d %lf", &ci[nc], &cj[nc], &cv[nc]) == 3) nc++;
    fclose(f);
    int *perm = (int *)L->Perm, *inverse = malloc(sizeof(int) * n);
    for (int k = 0; k < n; k++) inverse[perm[k]] = k;

    cholmod_dense *B = cholmod_zeros(n, 3, CHOLMOD_REAL, &c);   /* C, dense */
    cholmod_dense *PB = cholmod_zeros(n, 3, CHOLMOD_REAL, &c);  /* P C, dense */
    double *b = B->x, *pb = PB->x;
    for (int k = 0; k < nc; k++) {
        b[ci[k] + (size_t)n * cj[k]] += cv[k];
        pb[inverse[ci[k]] + (size_t)n * cj[k]] += cv[k];
    }
    cholmod_dense *B1 = cholmod_zeros(n, 1, CHOLMOD_REAL, &c);
    memcpy(B1->x, b, sizeof(double) * n);
    /* the pattern of P C, one sparse pattern per column */
    cholmod_sparse *Bset[3];
    for (int j = 0; j < 3; j++) {
        int rows[64], m = 0;
        for (int k = 0; k < nc; k++) if (cj[k] == j) rows[m++] = inverse[ci[k]];
        qsort(rows, m, sizeof(int), by_row);
        Bset[j] = cholmod_allocate_sparse(n, 1, m, 1, 1, 0, CHOLMOD_PATTERN, &c);
        memcpy(Bset[j]->i, rows, sizeof(int) * m);
        ((int *)Bset[j]->p)[0] = 0;
        ((int *)Bset[j]->p)[1] = m;
    }
    cholmod_dense *PB1[3], *Z[3] = {NULL, NULL, NULL}, *Y[3] = {NULL, NULL, NULL},
                  *E[3] = {NULL, NULL, NULL};
    cholmod_sparse *Zset[3] = {NULL, NULL, NULL};
    for (int j = 0; j < 3; j++) {
        PB1[j] = cholmod_zeros(n, 1, CHOLMOD_REAL, &c);
        memcpy(PB1[j]->x, pb + (size_t)n * j, sizeof(double) * n);
    }
    cholmod_dense *X1 = NULL, *X3 = NULL, *W = cholmod_zeros(n, 3, CHOLMOD_REAL, &c);
    cholmod_dense *Y1 = NULL, *E1 = NULL, *Y3 = NULL, *E3 = NULL, *WX = NULL, *WY = NULL,
                  *WE = NULL;
    double one, three, local1, local3, updown;
    BEST(one, cholmod_solve2(CHOLMOD_A, L, B1, NULL, &X1, NULL, &Y1, &E1, &c));
    BEST(three, cholmod_solve2(CHOLMOD_A, L, B, NULL, &X3, NULL, &Y3, &E3, &c));
    /* local right-hand sides: sparse forward solve, then D L' and P' on dense columns */
#define LOCAL(columns)                                                                   \
    do {                                                                                 \
        double *w = W->x;                                                                \
        for (int j = 0; j < columns; j++) {                                              \
            cholmod_solve2(CHOLMOD_L, L, PB1[j], Bset[j], &Z[j], &Zset[j], &Y[j], &E[j], \
                           &c);                                                          \
            double *z = Z[j]->x;                                                         \
            int *zi = Zset[j]->i, zn = ((int *)Zset[j]->p)[1];                           \
            double *wj = w + (size_t)n * j;                                              \
            memset(wj, 0, sizeof(double) * n);                                           \
            for (int k = 0; k < zn; k++) wj[zi[k]] = z[zi[k]];                           \
        }                                                                                \
        W->ncol = columns;                                                               \
        cholmod_solve2(CHOLMOD_DLt, L, W, NULL, &WX, NULL, &WY, &WE, &c);                \
        cholmod_solve2(CHOLMOD_Pt, L, WX, NULL, &WY, NULL, &WE, &Y1, &c);                \
        W->ncol = 3;                                                                     \
    } while (0)
    BEST(local1, LOCAL(1));
    double err1 = 0, scale1 = 0;
    for (int i = 0; i < n; i++) {
        double d = ((double *)WY->x)[i] - ((double *)X1->x)[i];
        err1 = d < 0 ? (-d > err1 ? -d : err1) : (d > err1 ? d : err1);
        double s = ((double *)X1->x)[i];
        if (s < 0) s = -s;
        if (s > scale1) scale1 = s;
    }
    BEST(local3, LOCAL(3));
    double err3 = 0, scale3 = 0;
    for (size_t i = 0; i < (size_t)n * 3; i++) {
        double d = ((double *)WY->x)[i] - ((double *)X3->x)[i];
        if (d < 0) d = -d;
        if (d > err3) err3 = d;
        double s = ((double *)X3->x)[i];
        if (s < 0) s = -s;
        if (s > scale3) scale3 = s;
    }
    /* a rank-3 update followed by the downdate that undoes it, halved */
    cholmod_sparse *Cs = cholmod_allocate_sparse(n, 3, nc, 1, 1, 0, CHOLMOD_REAL, &c);
    {
        int *p = Cs->p, *ii = Cs->i, q = 0;
        double *xx = Cs->x;
        for (int j = 0; j < 3; j++) {
            p[j] = q;
            int rows[64], m = 0;
            for (int k = 0; k < nc; k++) if (cj[k] == j) rows[m++] = ci[k];
            qsort(rows, m, sizeof(int), by_row);
            for (int a = 0; a < m; a++) {
                double v = 0;
                for (int k = 0; k < nc; k++) if (cj[k] == j && ci[k] == rows[a]) v += cv[k];
                ii[q] = rows[a];
                xx[q++] = 0.5 * v;
            }
        }
        p[3] = q;
    }
    cholmod_sparse *Cp = cholmod_submatrix(Cs, perm, n, NULL, -1, 1, 1, &c);
    BEST(updown, { cholmod_updown(1, Cp, L, &c); cholmod_updown(0, Cp, L, &c); });
    updown *= 0.5;
    int reach = 0;
    for (int j = 0; j < 3; j++) reach += ((int *)Zset[j]->p)[1];
    printf("n %d, nnz(L) %.0f, reach of the three columns %d rows\n", n, c.lnz, reach);
    printf("one dense solve                   %7.2f ms  1.00\n", 1e3 * one);
    printf("three dense columns               %7.2f ms  %.2f\n", 1e3 * three, three / one);
    printf("one local column (sparse forward) %7.2f ms  %.2f  (error %.1e relative)\n",
           1e3 * local1, local1 / one, err1 / scale1);
    printf("three local columns               %7.2f ms  %.2f  (error %.1e relative)\n",
           1e3 * local3, local3 / one, err3 / scale3);
    printf("rank-3 update or downdate         %7.2f ms  %.2f\n", 1e3 * updown, updown / one);
    cholmod_finish(&c);
    return 0;
}
