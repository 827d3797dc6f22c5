# Table 8, row 2 of the original report: REINFORCE with a learned baseline (critic 16 hidden) on Acrobot-v1, 1000 episodes
algorithm: reinforce
env: Acrobot-v1
baseline: true
policy_hidden: 32
critic_hidden: 16
learning_rate: 1.0e-3
critic_learning_rate: 1.0e-2
episodes: 1000
seeds: [0, 1, 2, 3, 4]
table: 8
row: 2
published_regret: 297337.6
label: "with baseline, 32 hidden, lr=1e-3, critic lr=1e-2"
