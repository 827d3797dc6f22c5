# Ablation: Table 1 row 1 (Figure 2) with the original's target sync: a copy at every update of every 20th episode (defect 2); compare with params/dqn/cartpole/type1-softmax-t1-lr1e-4.yaml
algorithm: dqn
env: CartPole-v1
aggregation: mean
policy: softmax
temperature: 1.0
learning_rate: 1.0e-4
episodes: 500
seeds: [0, 1, 2, 3, 4]
target_sync: seed_episodes
label: "Type 1, the seed's target sync"
