# Table 1, row 1 of the original report: Dueling DQN type 1 (mean aggregation) on CartPole-v1; drawn in Figure 2
algorithm: dqn
env: CartPole-v1
aggregation: mean
policy: softmax
temperature: 1.0
learning_rate: 1.0e-4
episodes: 500
seeds: [0, 1, 2, 3, 4]
table: 1
row: 1
figure: 2
published_regret: 160185.8
label: "Type 1, softmax tau=1, lr=1e-4"
