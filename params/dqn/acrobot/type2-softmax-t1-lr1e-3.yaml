# Table 4, row 1 of the original report: Dueling DQN type 2 (max aggregation) on Acrobot-v1; drawn in Figure 3
algorithm: dqn
env: Acrobot-v1
aggregation: max
policy: softmax
temperature: 1.0
learning_rate: 1.0e-3
episodes: 1000
seeds: [0, 1, 2, 3, 4]
table: 4
row: 1
figure: 3
published_regret: 252094.8
label: "Type 2, softmax tau=1, lr=1e-3"
results_from: "params/dqn/acrobot/fig4-type2-softmax-t1-lr1e-3.yaml"
