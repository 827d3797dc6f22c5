# Table 5, row 1 of the original report: REINFORCE without baseline on CartPole-v1, 1000 episodes
algorithm: reinforce
env: CartPole-v1
baseline: false
policy_hidden: 64
learning_rate: 1.0e-3
episodes: 1000
seeds: [0, 1, 2, 3, 4]
table: 5
row: 1
published_regret: 224202.6
label: "without baseline, 64 hidden, lr=1e-3"
