# Table 7, row 1 of the original report: REINFORCE without baseline on Acrobot-v1, 1000 episodes
algorithm: reinforce
env: Acrobot-v1
baseline: false
policy_hidden: 24
learning_rate: 1.0e-3
episodes: 1000
seeds: [0, 1, 2, 3, 4]
table: 7
row: 1
published_regret: 201706.8
label: "without baseline, 24 hidden, lr=1e-3"
