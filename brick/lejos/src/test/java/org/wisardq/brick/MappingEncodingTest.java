package org.wisardq.brick;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.util.ArrayList;
import java.util.List;
import java.util.Map;

import org.junit.jupiter.api.DynamicTest;
import org.junit.jupiter.api.Test;
import org.junit.jupiter.api.TestFactory;

/** mapping.json and encoding.json (Table 4 ev3 and Table 1 sonar13). */
class MappingEncodingTest {
    @TestFactory
    List<DynamicTest> everyCaseOfMappingJson() {
        List<Object> cases = Vectors.list(Vectors.load("mapping.json").get("cases"));
        assertTrue(cases.size() >= 5);
        List<DynamicTest> tests = new ArrayList<DynamicTest>();
        for (Object c : cases) {
            final Map<String, Object> cs = Vectors.obj(c);
            String name = "L=" + cs.get("input_bits") + " n=" + cs.get("tuple_size") + " seed=" + cs.get("seed");
            tests.add(DynamicTest.dynamicTest(name, () -> {
                SplitMix64 g = SplitMix64.forStream(Vectors.u64(cs.get("seed")), 1);
                int[][] m = TupleMapping.make(Vectors.i(cs.get("input_bits")), Vectors.i(cs.get("tuple_size")), g);
                List<Object> rows = new ArrayList<Object>();
                for (int[] row : m) {
                    List<Object> r = new ArrayList<Object>();
                    for (int v : row) {
                        r.add(v);
                    }
                    rows.add(r);
                }
                Vectors.assertSame(cs.get("mapping"), Vectors.roundTrip(rows), "mapping");
            }));
        }
        return tests;
    }

    @TestFactory
    List<DynamicTest> everyEv3CaseOfEncodingJson() {
        List<Object> cases = Vectors.list(Vectors.load("encoding.json").get("ev3"));
        assertTrue(cases.size() >= 24);
        List<DynamicTest> tests = new ArrayList<DynamicTest>();
        for (Object c : cases) {
            final Map<String, Object> cs = Vectors.obj(c);
            String name = cs.get("distance_cm") + " cm, L=" + cs.get("touch_left") + " R=" + cs.get("touch_right");
            tests.add(DynamicTest.dynamicTest(name, () -> assertEquals(cs.get("bits"), Encoding.bitsToString(
                    Encoding.ev3(Vectors.d(cs.get("distance_cm")), (Boolean) cs.get("touch_left"),
                            (Boolean) cs.get("touch_right"), Encoding.EV3_OBSTACLE_CM)))));
        }
        return tests;
    }

    @TestFactory
    List<DynamicTest> everySonar13CaseOfEncodingJson() {
        List<Object> cases = Vectors.list(Vectors.load("encoding.json").get("sonar13"));
        assertTrue(cases.size() >= 12);
        List<DynamicTest> tests = new ArrayList<DynamicTest>();
        int k = 0;
        for (Object c : cases) {
            final Map<String, Object> cs = Vectors.obj(c);
            tests.add(DynamicTest.dynamicTest("sonar13 case " + k++, () -> {
                List<Object> r = Vectors.list(cs.get("ranges"));
                double[] ranges = new double[r.size()];
                for (int i = 0; i < ranges.length; i++) {
                    ranges[i] = Vectors.d(r.get(i));
                }
                assertEquals(cs.get("bits"), Encoding.bitsToString(Encoding.sonar13(ranges, Vectors.d(cs.get("threshold")))));
            }));
        }
        return tests;
    }

    @Test
    void ev3FaultsReadAsNoObstacle() {
        String far = Encoding.bitsToString(Encoding.ev3(255.0, false, false, 30.0));
        assertEquals(far, Encoding.bitsToString(Encoding.ev3(Double.NaN, false, false, 30.0)));
        assertEquals(far, Encoding.bitsToString(Encoding.ev3(Double.POSITIVE_INFINITY, false, false, 30.0)));
        assertEquals(far, Encoding.bitsToString(Encoding.ev3(-1.0, false, false, 30.0)));
        assertEquals("000000000000000000000100011111", far); // Y cells only
    }

    @Test
    void sonar13NeedsThirteenRangesAndPatternsOnlyZeroOne() {
        assertThrows(IllegalArgumentException.class, () -> Encoding.sonar13(new double[12], 0.45));
        assertThrows(IllegalArgumentException.class, () -> Encoding.parseBits("012", 3));
        assertThrows(IllegalArgumentException.class, () -> Encoding.parseBits("01", 3));
    }
}
