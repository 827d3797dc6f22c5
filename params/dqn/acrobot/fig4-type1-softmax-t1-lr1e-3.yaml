# Figure 4 of the original report: Dueling DQN type 1 (mean aggregation) on Acrobot-v1, softmax tau=1, lr=1e-3, 10 seeds (seeds 0-4 also serve Table 3, row 1)
algorithm: dqn
env: Acrobot-v1
aggregation: mean
policy: softmax
temperature: 1.0
learning_rate: 1.0e-3
episodes: 1000
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
figure: 4
label: "Type 1, softmax tau=1, lr=1e-3"
