package org.wisardq.brick;

/** The agent's configuration: robot kind, encoder, AutoWiSARD, Q-learning, rewards (wisardq.presets). */
public final class AgentConfig {
    public static final String SONAR13 = "sonar13";
    public static final String EV3 = "ev3";

    public final String robot;
    public final double threshold;
    public final AutoWiSARDConfig autowisard;
    public final QConfig qlearning;
    public final RewardTable rewards;

    public AgentConfig(String robot, double threshold, AutoWiSARDConfig autowisard, QConfig qlearning, RewardTable rewards) {
        if (!SONAR13.equals(robot) && !EV3.equals(robot)) {
            throw new IllegalArgumentException("robot must be one of sonar13, ev3, got " + Json.quote(robot));
        }
        if (!(threshold > 0) || Double.isInfinite(threshold)) {
            throw new IllegalArgumentException("encoder threshold must be a positive number, got " + threshold);
        }
        if (autowisard.inputBits != Encoding.PATTERN_BITS) {
            throw new IllegalArgumentException("autowisard input_bits must be " + Encoding.PATTERN_BITS + " for the "
                    + robot + " encoder, got " + autowisard.inputBits);
        }
        if (qlearning.nActions != Actions.NAMES.length) {
            throw new IllegalArgumentException("n_actions must be " + Actions.NAMES.length + ", got " + qlearning.nActions);
        }
        if (qlearning.maxStates != autowisard.maxClasses) {
            throw new IllegalArgumentException("qlearning.max_states (" + qlearning.maxStates + ") must equal "
                    + "autowisard.max_classes (" + autowisard.maxClasses + "): one Q row per state");
        }
        this.robot = robot;
        this.threshold = threshold;
        this.autowisard = autowisard;
        this.qlearning = qlearning;
        this.rewards = rewards;
    }

    /** Encoder kind = robot kind (Table 1 for sonar13, Table 4 for ev3). */
    public String encoderKind() {
        return robot;
    }

    public long seed() {
        return autowisard.seed;
    }

    public AgentConfig withSeed(long seed) {
        return new AgentConfig(robot, threshold, autowisard.withSeed(seed), qlearning.withSeed(seed), rewards);
    }

    /** The same settings, seeds aside. */
    public boolean sameSettings(AgentConfig o) {
        return robot.equals(o.robot) && Double.compare(threshold, o.threshold) == 0
                && autowisard.sameSettings(o.autowisard) && qlearning.sameSettings(o.qlearning)
                && rewards.sameValues(o.rewards);
    }
}
