package org.wisardq.brick;

import java.io.IOException;
import java.util.LinkedHashMap;
import java.util.Map;

/**
 * AutoWiSARD + Q-learning, the seed paper's Figure 7 loop (conformance/README.md section 6).
 *
 * <pre>
 * s = learn(encode(sense()))                 before the first cycle (start)
 * a = act(s); hit = robot.act(a)
 * r = reward(a, last_spin, hit); update last_spin
 * s' = learn(encode(sense())); update(s, a, r, s'); s = s'
 * </pre>
 */
public final strictfp class Agent {
    /** What happened in one cycle. */
    public static final class Cycle {
        public final int state;
        public final int action;
        public final boolean hit;
        public final double movedM;
        public final double reward;
        public final int nextState;
        public final AutoWiSARD.Event event;

        Cycle(int state, int action, boolean hit, double movedM, double reward, int nextState, AutoWiSARD.Event event) {
            this.state = state;
            this.action = action;
            this.hit = hit;
            this.movedM = movedM;
            this.reward = reward;
            this.nextState = nextState;
            this.event = event;
        }
    }

    /** Called after every cycle. */
    public interface Listener {
        void onCycle(int index, Cycle cycle);
    }

    private final AgentConfig config;
    private final AutoWiSARD autowisard;
    private final QLearner q;
    private int lastSpin = RewardTable.NO_SPIN;
    private int state = -1;
    private AutoWiSARD.Event lastEvent;
    /** The knowledge file's "preset" and "settings" (what it was learned with): kept and written back, not used. */
    private final Map<String, Object> origin = new LinkedHashMap<String, Object>();

    public Agent(AgentConfig config) {
        this.config = config;
        this.autowisard = new AutoWiSARD(config.autowisard);
        this.q = new QLearner(config.qlearning);
    }

    /** The optional "preset" and "settings" keys of the knowledge this agent was loaded from (empty: none). */
    public Map<String, Object> origin() {
        return origin;
    }

    public AgentConfig config() {
        return config;
    }

    public AutoWiSARD autowisard() {
        return autowisard;
    }

    public QLearner q() {
        return q;
    }

    public int lastSpin() {
        return lastSpin;
    }

    void setLastSpin(int v) {
        lastSpin = v;
    }

    /** The current state; -1 before start(). */
    public int state() {
        return state;
    }

    /** Learn the first pattern; the loop can then act(). */
    public AutoWiSARD.Result start(byte[] bits) {
        return learn(bits);
    }

    public int act() {
        if (state < 0) {
            throw new IllegalStateException("call start() with a first reading before act()");
        }
        return q.act(state);
    }

    /** Reward the action, learn the new pattern, update Q. */
    public Cycle feedback(int action, boolean hit, byte[] nextBits) {
        boolean blocked = hit && action == Actions.FORWARD;
        double r = config.rewards.reward(action, lastSpin, blocked);
        lastSpin = RewardTable.nextLastSpin(action, lastSpin);
        int s = state;
        AutoWiSARD.Result next = learn(nextBits);
        q.update(s, action, r, next.state);
        return new Cycle(s, action, blocked, 0.0, r, next.state, next.event);
    }

    private AutoWiSARD.Result learn(byte[] bits) {
        AutoWiSARD.Result res = autowisard.learn(bits);
        q.ensureState(res.state);
        state = res.state;
        lastEvent = res.event;
        return res;
    }

    public AutoWiSARD.Event lastEvent() {
        return lastEvent;
    }

    public byte[] encode(EV3Reading reading) {
        if (!AgentConfig.EV3.equals(config.robot)) {
            throw new IllegalStateException("an ev3 reading reached an agent configured for " + Json.quote(config.robot));
        }
        return Encoding.ev3(reading, config.threshold);
    }

    /** One cycle on a robot (start() first). */
    public Cycle cycle(Robot robot) throws IOException {
        int s = state;
        int a = act();
        Outcome outcome = robot.act(a);
        Cycle c = feedback(a, outcome.hit, encode(robot.sense()));
        return new Cycle(s, a, c.hit, outcome.movedM, c.reward, c.nextState, c.event);
    }

    /**
     * Run up to {@code cycles} cycles, starting from the robot's reading if not started yet; stops
     * early (between cycles) when the robot reports a stop request. Returns the cycles run.
     */
    public int run(Robot robot, int cycles, Listener listener) throws IOException {
        if (cycles < 0) {
            throw new IllegalArgumentException("cycles must be >= 0, got " + cycles);
        }
        if (state < 0) {
            start(encode(robot.sense()));
        }
        for (int i = 0; i < cycles; i++) {
            if (robot.stopRequested()) {
                return i;
            }
            Cycle c = cycle(robot);
            if (listener != null) {
                listener.onCycle(i, c);
            }
        }
        return cycles;
    }
}
