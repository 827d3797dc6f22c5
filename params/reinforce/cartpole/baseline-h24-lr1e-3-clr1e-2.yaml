# Table 6, row 1 of the original report: REINFORCE with a learned baseline (critic 16 hidden) on CartPole-v1, 1000 episodes
algorithm: reinforce
env: CartPole-v1
baseline: true
policy_hidden: 24
critic_hidden: 16
learning_rate: 1.0e-3
critic_learning_rate: 1.0e-2
episodes: 1000
seeds: [0, 1, 2, 3, 4]
table: 6
row: 1
published_regret: 299171.4
label: "with baseline, 24 hidden, lr=1e-3, critic lr=1e-2"
