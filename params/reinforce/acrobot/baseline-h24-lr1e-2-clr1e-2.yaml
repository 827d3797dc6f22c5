# Table 8, row 3 of the original report: REINFORCE with a learned baseline (critic 16 hidden) on Acrobot-v1, 1000 episodes
algorithm: reinforce
env: Acrobot-v1
baseline: true
policy_hidden: 24
critic_hidden: 16
learning_rate: 1.0e-2
critic_learning_rate: 1.0e-2
episodes: 1000
seeds: [0, 1, 2, 3, 4]
table: 8
row: 3
published_regret: 124653.2
label: "with baseline, 24 hidden, lr=1e-2, critic lr=1e-2"
