# The reader's yardstick for the seeds that never learn (not a run of the original report): how
# often a uniform random policy reaches Acrobot-v1's goal within the 500-step time limit.
# 20 seeds x 100 episodes = 2,000 episodes, each on its seed's own env.
algorithm: uniform
env: Acrobot-v1
episodes: 100
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19]
eval_episodes: 0
label: "uniform random policy"
