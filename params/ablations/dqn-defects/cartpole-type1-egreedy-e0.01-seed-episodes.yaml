# Ablation: Table 1 row 3 with one defect of the original's code: the target copied at every update of every 20th episode (defect 2); compare with params/dqn/cartpole/type1-egreedy-e0.01-lr1e-3.yaml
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
target_sync: seed_episodes
label: "target sync by episode"
