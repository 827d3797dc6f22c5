# The smoke profile: a few episodes and 2 seeds per run, so the whole sweep takes a couple of
# minutes; results go to reports/profiles/smoke/ and never overwrite the full profile's.
episodes: 4
seeds: [0, 1]
eval_episodes: 2
