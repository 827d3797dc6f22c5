# The study and the replica retrained as written (no overrides) on another kind of CPU than the
# one most committed runs were made on: an AMD EPYC with AVX-512 and bfloat16 (2 cores), in this
# workplace's environment (OPENBLAS_CORETYPE=Haswell). Its runs go to
# reports/profiles/cpu-amd-epyc-avx512/ and never replace the full profile's; the full report's
# appendix compares the two (which table rows and verdicts hold across kinds of CPU).
#   .venv/bin/python -m rlstudy sweep --profile cpu-amd-epyc-avx512 --only '[dru]*/*/*'
# (the glob takes dqn/, reinforce/, uniform/ and replica/ runs: every run but the ablations)
{}
