# The study and the replica retrained as written (no overrides) on another kind of CPU than the
# one most committed runs were made on: an AMD EPYC with AVX-512 and bfloat16 (2 cores), in this
# workplace's environment (OPENBLAS_CORETYPE=Haswell). Its runs go to
# reports/profiles/cpu-amd-epyc-avx512/ and never replace the full profile's; the full report's
# appendix compares the two (which table rows and verdicts hold across kinds of CPU).
#   .venv/bin/python -m rlstudy sweep --profile cpu-amd-epyc-avx512 --only '[dru]*/*/*'
# (the glob takes dqn/, reinforce/, uniform/ and replica/ runs: every run but the ablations).
# Trained 24 December 2026 (68 runs, 4,770 s on two workers). The 9 replica runs that the full
# profile itself first trained on this machine that day (its Figure 4-6 and fresh-seed runs)
# were copied in, not retrained: same kind, same environment, the same files by construction.
# Its own findings (claims.csv, rows.csv) and report.html beside the runs:
#   .venv/bin/python -m rlstudy report --profile cpu-amd-epyc-avx512 --no-pdf
{}
