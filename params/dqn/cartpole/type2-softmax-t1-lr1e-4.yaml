# Table 2, row 1 of the original report: Dueling DQN type 2 (max aggregation) on CartPole-v1; drawn in Figure 2
algorithm: dqn
env: CartPole-v1
aggregation: max
policy: softmax
temperature: 1.0
learning_rate: 1.0e-4
episodes: 500
seeds: [0, 1, 2, 3, 4]
table: 2
row: 1
figure: 2
published_regret: 167370.2
label: "Type 2, softmax tau=1, lr=1e-4"
