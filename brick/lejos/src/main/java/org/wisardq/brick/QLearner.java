package org.wisardq.brick;

import java.util.ArrayList;
import java.util.List;

/**
 * Tabular Q-learning with one row per invented state (conformance/README.md section 5).
 *
 * <p>act: one random() every cycle, below(n_actions) when exploring, else greedy (ties to the
 * lowest index). update: m = max Q[s'], target = r + gamma * m, delta = target - Q[s][a],
 * Q[s][a] = Q[s][a] + alpha * delta, each step rounded in IEEE double in this order.
 * The draw compares against {@link QConfig#epsilonAt} of the actions chosen so far ({@link #steps()}),
 * which act() then counts up: the constant epsilon, or the schedule's.
 */
public final strictfp class QLearner {
    public static final int QLEARNING_STREAM = 2;

    private final QConfig config;
    private final SplitMix64 rng;
    private final List<double[]> table = new ArrayList<double[]>();
    /** Actions chosen so far in the learner's life: the epsilon schedule's clock. */
    private long steps;

    public QLearner(QConfig config) {
        this.config = config;
        this.rng = SplitMix64.forStream(config.seed, QLEARNING_STREAM);
    }

    public QConfig config() {
        return config;
    }

    public SplitMix64 rng() {
        return rng;
    }

    public int states() {
        return table.size();
    }

    /** Row s (live). */
    public double[] row(int s) {
        check(s);
        return table.get(s);
    }

    /** Grow the table to hold state s (new rows are zeros). */
    public void ensureState(int s) {
        if (s < 0 || s >= config.maxStates) {
            throw new IllegalArgumentException("state " + s + " outside the table's capacity " + config.maxStates);
        }
        while (table.size() <= s) {
            table.add(new double[config.nActions]);
        }
    }

    public int greedy(int s) {
        double[] q = row(s);
        int best = 0;
        for (int a = 1; a < q.length; a++) {
            if (q[a] > q[best]) {
                best = a;
            }
        }
        return best;
    }

    /** Actions chosen so far (qlearning.steps of the knowledge file when the config has a schedule). */
    public long steps() {
        return steps;
    }

    /** The exploration rate of the next action: epsilon, or the schedule's value at {@link #steps()}. */
    public double epsilon() {
        return config.epsilonAt(steps);
    }

    public int act(int s) {
        check(s);
        double epsilon = epsilon();
        steps++;
        if (rng.random() < epsilon) {
            return rng.belowInt(config.nActions);
        }
        return greedy(s);
    }

    public void update(int s, int a, double r, int sNext) {
        check(s);
        check(sNext);
        if (a < 0 || a >= config.nActions) {
            throw new IllegalArgumentException("action must be in [0, " + config.nActions + "), got " + a);
        }
        double[] next = table.get(sNext);
        double m = next[0];
        for (int b = 1; b < next.length; b++) {
            if (next[b] > m) {
                m = next[b];
            }
        }
        double[] q = table.get(s);
        double target = r + config.gamma * m;
        double delta = target - q[a];
        q[a] = q[a] + config.alpha * delta;
    }

    private void check(int s) {
        if (s < 0 || s >= table.size()) {
            throw new IllegalArgumentException("state must be in [0, " + table.size() + "), got " + s);
        }
    }

    void restore(List<double[]> rows, long rngState, long restoredSteps) {
        table.clear();
        table.addAll(rows);
        rng.setState(rngState);
        steps = restoredSteps;
    }
}
