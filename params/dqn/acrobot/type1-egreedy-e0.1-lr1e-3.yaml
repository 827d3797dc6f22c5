# Table 3, row 3 of the original report: Dueling DQN type 1 (mean aggregation) on Acrobot-v1
algorithm: dqn
env: Acrobot-v1
aggregation: mean
policy: epsilon_greedy
epsilon: 0.1
epsilon_min: 1.0e-4
epsilon_decay: 0.99
learning_rate: 1.0e-3
episodes: 1000
seeds: [0, 1, 2, 3, 4]
table: 3
row: 3
published_regret: 196055.0
label: "Type 1, epsilon-greedy eps=0.1, lr=1e-3"
