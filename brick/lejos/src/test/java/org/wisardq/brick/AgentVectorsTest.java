package org.wisardq.brick;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.util.ArrayList;
import java.util.Arrays;
import java.util.List;

import org.junit.jupiter.api.DynamicContainer;
import org.junit.jupiter.api.DynamicNode;
import org.junit.jupiter.api.DynamicTest;
import org.junit.jupiter.api.TestFactory;

/** Every agent-*.json replays exactly: start, every cycle, and the final knowledge sections. */
class AgentVectorsTest {
    @TestFactory
    List<DynamicNode> everyAgentVector() {
        List<String> files = Vectors.agentVectors();
        assertTrue(files.size() >= 4, "expected at least 4 agent vectors, found " + files);
        List<DynamicNode> nodes = new ArrayList<DynamicNode>();
        for (final String f : files) {
            nodes.add(DynamicContainer.dynamicContainer(f, Arrays.asList(
                    DynamicTest.dynamicTest("start, cycles and knowledge", () -> replay(new Replay(f))))));
        }
        return nodes;
    }

    private static void replay(Replay r) {
        assertEquals(r.cycles() + 1, r.patterns.size(), "cycles + 1 inputs");
        Agent agent = new Agent(r.config);
        AutoWiSARD.Result s0 = agent.start(r.patterns.get(0));
        Vectors.assertSame(r.expected().get("start"), Vectors.roundTrip(Arrays.<Object>asList(s0.state, s0.event.jsonName)),
                r.name + " start");
        List<Object> cycles = Replay.run(agent, r, 0, r.cycles());
        Vectors.assertSame(r.expected().get("cycles"), Vectors.roundTrip(cycles), r.name + " cycles");
        Vectors.assertSame(r.expected().get("knowledge"), Replay.sections(agent), r.name + " knowledge");
        Object eps = r.expected().get("epsilon");
        assertEquals(r.config.qlearning.scheduled(), eps != null, "expected.epsilon exactly with a schedule");
        if (eps != null) {
            epsilons(r, Vectors.list(eps));
        }
    }

    /** The schedule's value each cycle draws against, bit for bit (README section 5). */
    private static void epsilons(Replay r, List<Object> expected) {
        Agent agent = new Agent(r.config);
        agent.start(r.patterns.get(0));
        List<Object> got = new ArrayList<Object>();
        for (int i = 0; i < r.cycles(); i++) {
            got.add(agent.q().epsilon());
            int a = agent.act();
            agent.feedback(a, r.hits.get(i), r.patterns.get(i + 1));
        }
        Vectors.assertSame(expected, Vectors.roundTrip(got), r.name + " epsilon");
        assertEquals(r.cycles(), agent.q().steps());
    }

    @org.junit.jupiter.api.Test
    void aVectorCrossesTheEndOfAnEpsilonSchedule() {
        Replay r = new Replay("agent-nav-ev3-readings.json");
        QConfig q = r.config.qlearning;
        assertTrue(q.scheduled() && q.epsilonCycles > 0 && q.epsilonCycles < r.cycles(), "anneal and constant tail");
        assertEquals(q.epsilonEnd, q.epsilonAt(r.cycles()), 0.0);
        assertTrue(q.epsilonAt(q.epsilonCycles - 1) > q.epsilonEnd);
        assertEquals(q.epsilon, q.epsilonAt(0), 0.0);
    }
}
