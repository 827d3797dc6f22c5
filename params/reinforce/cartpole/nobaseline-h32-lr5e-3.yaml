# Table 5, row 2 of the original report: REINFORCE without baseline on CartPole-v1, 500 episodes; drawn in Figure 5
algorithm: reinforce
env: CartPole-v1
baseline: false
policy_hidden: 32
learning_rate: 5.0e-3
episodes: 500
seeds: [0, 1, 2, 3, 4]
table: 5
row: 2
figure: 5
published_regret: 96623.0
label: "without baseline, 32 hidden, lr=5e-3"
results_from: "params/reinforce/cartpole/fig5-nobaseline-h32-lr5e-3.yaml"
