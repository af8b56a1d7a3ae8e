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
    }
}
