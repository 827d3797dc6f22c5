# The smoke profile: 4 episodes and 2 seeds per run, to check that every params file runs
# and the report builds, not to learn anything. Measured on a 2-core machine (December 2026,
# 2 at a time): 69 runs in 572 s (about 8 s a run, mostly a notebook's start-up) and the
# report in 47 s; with all 92 runs, about 14 minutes from scratch.
# Results go to reports/profiles/smoke/ and never overwrite the full profile's.
episodes: 4
seeds: [0, 1]
eval_episodes: 2
