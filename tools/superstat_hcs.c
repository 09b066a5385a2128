/* The HCS as a mixture of Maxwellians (core/superstat.h, docs/theory.md 6.9).
 *
 *   superstat_hcs EPS BETA "m,sigma,n,q;..."
 *
 * Prints one JSON line: whether the closure has an accepted root, and per
 * species its temperature ratios and cumulants beside the paper's (the
 * Maxwellian HCS it starts from), with the cooling rates, and the family
 * of the root (superstat.h).  The served extended model's HCS where it has
 * a root. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/hcs.h"
#include "core/limits.h"
#include "core/mixture.h"
#include "core/superstat.h"

int main(int argc, char **argv)
{
    if (argc != 4) {
        fprintf(stderr, "usage: superstat_hcs EPS BETA \"m,sigma,n,q;...\"\n");
        return 2;
    }
    double eps = atof(argv[1]), beta = atof(argv[2]);
    double m[GM_SUPERSTAT_MAX_SPECIES], sg[GM_SUPERSTAT_MAX_SPECIES], nn[GM_SUPERSTAT_MAX_SPECIES],
        q[GM_SUPERSTAT_MAX_SPECIES];
    size_t n = 0;
    for (char *tok = strtok(argv[3], ";"); tok != NULL; tok = strtok(NULL, ";")) {
        if (n == GM_SUPERSTAT_MAX_SPECIES ||
            sscanf(tok, "%lf,%lf,%lf,%lf", &m[n], &sg[n], &nn[n], &q[n]) != 4) {
            fprintf(stderr, "superstat_hcs: species \"%s\": want m,sigma,n,q (at most %d)\n", tok,
                    GM_SUPERSTAT_MAX_SPECIES);
            return 2;
        }
        n++;
    }
    gm_error err;
    gm_mixture *mix = gm_mixture_alloc(n);
    int status = mix != NULL ? GM_OK : GM_ENOMEM;
    for (size_t k = 0; k < n && status == GM_OK; k++)
        status = gm_mixture_set_species(mix, k, m[k], sg[k], nn[k], q[k], &err);
    if (status == GM_OK)
        status = gm_mixture_set_restitution(mix, eps, beta, &err);
    if (status == GM_OK)
        status = gm_mixture_prepare(mix, &err);
    double T_tr[GM_SUPERSTAT_MAX_SPECIES], T_rot[GM_SUPERSTAT_MAX_SPECIES];
    gm_hcs_result hr;
    gm_hcs_workspace *w = status == GM_OK ? gm_hcs_alloc(mix) : NULL;
    if (status == GM_OK)
        status =
            w != NULL ? gm_hcs_solve(w, 1.0, NULL, NULL, 0, T_tr, T_rot, &hr, &err) : GM_ENOMEM;
    gm_hcs_free(w);
    if (status != GM_OK) {
        printf("{\"accepted\":false,\"error\":\"the paper's HCS: %s\"}\n", err.message);
        gm_mixture_free(mix);
        return 1;
    }
    double P_tr[GM_SUPERSTAT_MAX_SPECIES], P_rot[GM_SUPERSTAT_MAX_SPECIES];
    memcpy(P_tr, T_tr, sizeof P_tr);
    memcpy(P_rot, T_rot, sizeof P_rot);
    double a20[GM_SUPERSTAT_MAX_SPECIES], a02[GM_SUPERSTAT_MAX_SPECIES],
        a11[GM_SUPERSTAT_MAX_SPECIES];
    gm_superstat_result sr;
    status = gm_superstat_hcs(mix, 0, hr.cooling_rate, T_tr, T_rot, a20, a02, a11, &sr, &err);
    if (status != GM_OK) {
        printf("{\"accepted\":false,\"why\":\"%s\",\"zeta_paper\":%.17g}\n", err.message,
               hr.cooling_rate);
        gm_mixture_free(mix);
        return 0;
    }
    printf("{\"accepted\":true,\"family\":\"%s\",\"residual\":%.3g,\"fit_check\":%.3g,"
           "\"evaluations\":%d,\"zeta_paper\":%.17g,\"zeta\":%.17g,\"species\":[",
           sr.family == GM_SUPERSTAT_COUPLED ? "coupled" : "lognormal", sr.residual, sr.fit_check,
           sr.evaluations, hr.cooling_rate, sr.cooling_rate);
    for (size_t k = 0; k < n; k++) {
        int rot = mix->rotates[k];
        printf("%s{\"ratio\":%.17g,\"paper_ratio\":%.17g,\"rot_tr\":%.17g,\"paper_rot_tr\":%.17g,"
               "\"a20\":%.6g,\"a02\":%.6g,\"a11\":%.6g,\"%s\":%.6g}",
               k ? "," : "", T_tr[k] / T_tr[0], P_tr[k] / P_tr[0], rot ? T_rot[k] / T_tr[k] : 0.0,
               rot ? P_rot[k] / P_tr[k] : 0.0, a20[k], rot ? a02[k] : 0.0, rot ? a11[k] : 0.0,
               sr.family == GM_SUPERSTAT_COUPLED ? "lam" : "r", sr.param[k][4]);
    }
    printf("]}\n");
    gm_mixture_free(mix);
    return 0;
}
