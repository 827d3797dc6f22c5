# Table 6, row 5 of the original report: REINFORCE with a learned baseline (critic 16 hidden) on CartPole-v1, 500 episodes; drawn in Figure 5
algorithm: reinforce
env: CartPole-v1
baseline: true
policy_hidden: 32
critic_hidden: 16
learning_rate: 1.0e-2
critic_learning_rate: 5.0e-3
episodes: 500
seeds: [0, 1, 2, 3, 4]
table: 6
row: 5
figure: 5
published_regret: 65617.4
label: "with baseline, 32 hidden, lr=1e-2, critic lr=5e-3"
results_from: "params/reinforce/cartpole/fig5-baseline-h32-lr1e-2-clr5e-3.yaml"
