# The smoke profile: 4 episodes and 2 seeds per run, to check that every params file runs
# and the report builds, not to learn anything. Last measured: the whole smoke sweep took
# 155 s for 51 runs (2 at a time on a 2-core machine, 2026-12). It now has 78 runs (the
# replica variant added 27), not yet timed; scaled by the run count, about 4 minutes.
# Results go to reports/profiles/smoke/ and never overwrite the full profile's.
episodes: 4
seeds: [0, 1]
eval_episodes: 2
