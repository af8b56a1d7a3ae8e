package org.wisardq.brick;

import java.math.BigInteger;
import java.util.ArrayList;
import java.util.List;
import java.util.Map;

/** One agent-*.json vector: its config, inputs (as patterns) and hits, and the replay of section 6. */
final class Replay {
    final String name;
    final Map<String, Object> vector;
    final AgentConfig config;
    final List<byte[]> patterns = new ArrayList<byte[]>();
    /** Raw EV3 readings when the vector has them (null for pattern vectors). */
    final List<EV3Reading> readings;
    final List<Boolean> hits = new ArrayList<Boolean>();

    Replay(String file) {
        this.name = file;
        this.vector = Vectors.load(file);
        try {
            AgentConfig c = Knowledge.agentConfig(vector.get("config"), file);
            this.config = c.withSeed(Vectors.u64(vector.get("seed")));
        } catch (KnowledgeException e) {
            throw new AssertionError(e.getMessage(), e);
        }
        Map<String, Object> input = Vectors.obj(vector.get("input"));
        if (input.containsKey("patterns")) {
            readings = null;
            for (Object p : Vectors.list(input.get("patterns"))) {
                patterns.add(Encoding.parseBits((String) p, Encoding.PATTERN_BITS));
            }
        } else {
            readings = new ArrayList<EV3Reading>();
            for (Object r : Vectors.list(input.get("readings"))) {
                List<Object> t = Vectors.list(r);
                EV3Reading reading = new EV3Reading(Vectors.d(t.get(0)), (Boolean) t.get(1), (Boolean) t.get(2));
                readings.add(reading);
                patterns.add(Encoding.ev3(reading, config.threshold));
            }
        }
        for (Object h : Vectors.list(vector.get("hits"))) {
            hits.add(((BigInteger) h).signum() != 0);
        }
    }

    int cycles() {
        return hits.size();
    }

    Map<String, Object> expected() {
        return Vectors.obj(vector.get("expected"));
    }

    /** Section 6 as a list of [state, action, reward, next_state, event] rows, from cycle `from` to `to`. */
    static List<Object> run(Agent agent, Replay r, int from, int to) {
        List<Object> rows = new ArrayList<Object>();
        for (int i = from; i < to; i++) {
            int s = agent.state();
            int a = agent.act();
            Agent.Cycle c = agent.feedback(a, r.hits.get(i), r.patterns.get(i + 1));
            List<Object> row = new ArrayList<Object>();
            row.add(s);
            row.add(a);
            row.add(c.reward);
            row.add(c.nextState);
            row.add(c.event.jsonName);
            rows.add(row);
        }
        return rows;
    }

    /** The autowisard, qlearning and rng sections of the agent's knowledge, parsed back from JSON text. */
    static Map<String, Object> sections(Agent agent) {
        Map<String, Object> k = Vectors.obj(Vectors.roundTrip(Knowledge.toJson(agent)));
        k.keySet().retainAll(java.util.Arrays.asList("autowisard", "qlearning", "rng"));
        return k;
    }
}
