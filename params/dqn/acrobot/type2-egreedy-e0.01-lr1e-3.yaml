# Table 4, row 2 of the original report: Dueling DQN type 2 (max aggregation) on Acrobot-v1
algorithm: dqn
env: Acrobot-v1
aggregation: max
policy: epsilon_greedy
epsilon: 1.0e-2
epsilon_min: 1.0e-4
epsilon_decay: 0.99
learning_rate: 1.0e-3
episodes: 1000
seeds: [0, 1, 2, 3, 4]
table: 4
row: 2
published_regret: 260968.2
label: "Type 2, epsilon-greedy eps=0.01, lr=1e-3"
