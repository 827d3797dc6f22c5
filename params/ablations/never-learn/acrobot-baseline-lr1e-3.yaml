# Ablation: (seeds that never learn) Figure 6's run with baseline at a smaller policy step size (lr 1e-3; critic lr 1e-2 as there); compare with params/reinforce/acrobot/fig6-baseline-h32-lr1e-2-clr1e-2.yaml
algorithm: reinforce
env: Acrobot-v1
baseline: true
policy_hidden: 32
critic_hidden: 16
learning_rate: 1.0e-3
critic_learning_rate: 1.0e-2
episodes: 500
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19]
label: "with baseline, lr=1e-3, critic lr=1e-2"
