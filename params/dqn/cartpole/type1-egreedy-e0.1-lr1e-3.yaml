# Table 1, row 4 of the original report: Dueling DQN type 1 (mean aggregation) on CartPole-v1
algorithm: dqn
env: CartPole-v1
aggregation: mean
policy: epsilon_greedy
epsilon: 0.1
epsilon_min: 1.0e-4
epsilon_decay: 0.99
learning_rate: 1.0e-3
episodes: 500
seeds: [0, 1, 2, 3, 4]
table: 1
row: 4
published_regret: 229362.8
label: "Type 1, epsilon-greedy eps=0.1, lr=1e-3"
