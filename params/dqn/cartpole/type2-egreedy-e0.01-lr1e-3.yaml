# Table 2, row 3 of the original report: Dueling DQN type 2 (max aggregation) on CartPole-v1
algorithm: dqn
env: CartPole-v1
aggregation: max
policy: epsilon_greedy
epsilon: 1.0e-2
epsilon_min: 1.0e-4
epsilon_decay: 0.99
learning_rate: 1.0e-3
episodes: 500
seeds: [0, 1, 2, 3, 4]
table: 2
row: 3
published_regret: 223633.8
label: "Type 2, epsilon-greedy eps=0.01, lr=1e-3"
