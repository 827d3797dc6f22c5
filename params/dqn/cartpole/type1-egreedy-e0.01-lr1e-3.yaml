# Table 1, row 3 of the original report: Dueling DQN type 1 (mean aggregation) on CartPole-v1
algorithm: dqn
env: CartPole-v1
aggregation: mean
policy: epsilon_greedy
epsilon: 1.0e-2
epsilon_min: 1.0e-4
epsilon_decay: 0.99
learning_rate: 1.0e-3
episodes: 500
seeds: [0, 1, 2, 3, 4]
table: 1
row: 3
published_regret: 245299.2
label: "Type 1, epsilon-greedy eps=0.01, lr=1e-3"
