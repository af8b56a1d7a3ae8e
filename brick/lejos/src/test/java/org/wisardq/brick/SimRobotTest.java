package org.wisardq.brick;

import static org.junit.jupiter.api.Assertions.assertEquals;
import static org.junit.jupiter.api.Assertions.assertFalse;
import static org.junit.jupiter.api.Assertions.assertThrows;
import static org.junit.jupiter.api.Assertions.assertTrue;

import java.io.IOException;
import java.net.InetAddress;
import java.net.ServerSocket;
import java.util.Arrays;

import org.junit.jupiter.api.Test;

/** The --sim client against a scripted ServerSocket (no wisardq needed). */
class SimRobotTest {
    @Test
    void sendsTheProtocolAndParsesReplies() throws Exception {
        try (FakeServer server = new FakeServer((req, i) -> {
            switch ((String) req.get("op")) {
                case "sense":
                    return i == 0 ? "{\"ok\": true, \"reading\": {\"distance_cm\": 12.5, \"touch_left\": false, \"touch_right\": true}}"
                            : "{\"reading\": {\"touch_right\": false, \"distance_cm\": null, \"touch_left\": true}, \"ok\": true}";
                case "act":
                    return "{\"ok\": true, \"hit\": " + (Vectors.i(req.get("action")) == 0) + ", \"moved_m\": 0.03}";
                case "reset":
                    return "{\"ok\": true}";
                default:
                    return "{\"ok\": true}";
            }
        })) {
            SimRobot r = new SimRobot("127.0.0.1", server.port(), 5000);
            EV3Reading a = r.sense();
            assertEquals(12.5, a.distanceCm);
            assertFalse(a.touchLeft);
            assertTrue(a.touchRight);
            EV3Reading b = r.sense();
            assertTrue(Double.isNaN(b.distanceCm), "null distance = no echo");
            assertTrue(b.touchLeft);
            Outcome o = r.act(0);
            assertTrue(o.hit);
            assertEquals(0.03, o.movedM);
            assertFalse(r.act(2).hit);
            r.reset(-1L); // 2^64 - 1
            r.close();
            r.close(); // idempotent
            server.close();
            assertEquals(Arrays.asList("{\"op\": \"sense\"}", "{\"op\": \"sense\"}", "{\"op\": \"act\", \"action\": 0}",
                    "{\"op\": \"act\", \"action\": 2}", "{\"op\": \"reset\", \"seed\": 18446744073709551615}",
                    "{\"op\": \"close\"}"), server.requests);
            assertTrue(server.failure == null, String.valueOf(server.failure));
            assertTrue(Double.isNaN(Encoding.ev3(b, 30.0)[0]) == false);
        }
    }

    @Test
    void errorRepliesCarryTheServersMessage() throws Exception {
        try (FakeServer server = new FakeServer((req, i) -> "{\"ok\": false, \"error\": \"action must be 0, 1 or 2\"}")) {
            SimRobot r = new SimRobot("127.0.0.1", server.port(), 5000);
            IOException e = assertThrows(IOException.class, () -> r.act(0));
            assertTrue(e.getMessage().contains("action must be 0, 1 or 2") && e.getMessage().contains("\"act\""), e.getMessage());
            r.close();
        }
    }

    @Test
    void malformedRepliesAreClearErrors() throws Exception {
        String[] bad = {"not json", "[1]", "{\"hit\": false}", "{\"ok\": true, \"hit\": \"no\"}", "{\"ok\": true, \"reading\": 5}",
            "{\"ok\": true, \"reading\": {\"ranges\": [1, 2]}}", "{\"ok\": true, \"reading\": {\"distance_cm\": \"far\", "
                + "\"touch_left\": false, \"touch_right\": false}}"};
        String[] mention = {"not JSON", "not a JSON object", "\"ok\"", "hit", "reading", "sonar13", "distance_cm"};
        for (int k = 0; k < bad.length; k++) {
            final String reply = bad[k];
            try (FakeServer server = new FakeServer((req, i) -> "close".equals(req.get("op")) ? "{\"ok\": true}" : reply)) {
                SimRobot r = new SimRobot("127.0.0.1", server.port(), 5000);
                IOException e = assertThrows(IOException.class, () -> {
                    if (reply.contains("reading")) {
                        r.sense();
                    } else {
                        r.act(1);
                    }
                }, reply);
                assertTrue(e.getMessage().contains(mention[k]), reply + " -> " + e.getMessage());
                r.close();
            }
        }
    }

    @Test
    void hangUpAndTimeoutAndRefusedConnectionAreClearErrors() throws Exception {
        try (FakeServer server = new FakeServer((req, i) -> null)) {
            SimRobot r = new SimRobot("127.0.0.1", server.port(), 5000);
            IOException e = assertThrows(IOException.class, r::sense);
            assertTrue(e.getMessage().contains("closed the connection"), e.getMessage());
            r.close();
        }
        try (ServerSocket silent = new ServerSocket(0, 1, InetAddress.getLoopbackAddress())) {
            SimRobot r = new SimRobot("127.0.0.1", silent.getLocalPort(), 300); // accepted by the backlog, never answered
            IOException e = assertThrows(IOException.class, r::sense);
            assertTrue(e.getMessage().contains("no reply"), e.getMessage());
        }
        int port;
        try (ServerSocket s = new ServerSocket(0, 1, InetAddress.getLoopbackAddress())) {
            port = s.getLocalPort();
        }
        final int closedPort = port;
        IOException e = assertThrows(IOException.class, () -> new SimRobot("127.0.0.1", closedPort, 2000));
        assertTrue(e.getMessage().contains("cannot connect") && e.getMessage().contains("127.0.0.1:" + closedPort), e.getMessage());
    }

    static final String TOKEN = "s3cret-token-0123456789";

    /** A server with a token, as wisardq serve answers: hello with TOKEN first, or an error and a hang-up. */
    static FakeServer.Handler withToken(final String token) {
        return (req, i) -> {
            if ("hello".equals(req.get("op"))) {
                return token.equals(req.get("token")) ? "{\"ok\": true}" : "{\"ok\": false, \"error\": \"wrong token\"}";
            }
            if (i == 0) {
                return "{\"ok\": false, \"error\": \"this server needs a token: send {\\\"op\\\": \\\"hello\\\", "
                        + "\\\"token\\\": ...} as the first request\"}";
            }
            if ("sense".equals(req.get("op"))) {
                return "{\"ok\": true, \"reading\": {\"distance_cm\": 40.0, \"touch_left\": false, \"touch_right\": false}}";
            }
            if ("act".equals(req.get("op"))) {
                return "{\"ok\": true, \"hit\": false, \"moved_m\": 0.03}";
            }
            return "{\"ok\": true}";
        };
    }

    @Test
    void withATokenTheHelloIsTheFirstRequest() throws Exception {
        try (FakeServer server = new FakeServer(withToken(TOKEN))) {
            SimRobot r = new SimRobot("127.0.0.1", server.port(), 5000, TOKEN);
            assertEquals(40.0, r.sense().distanceCm);
            r.reset(3);
            r.close();
            server.close();
            assertEquals(Arrays.asList("{\"op\": \"hello\", \"token\": \"" + TOKEN + "\"}", "{\"op\": \"sense\"}",
                    "{\"op\": \"reset\", \"seed\": 3}", "{\"op\": \"close\"}"), server.requests);
            assertTrue(server.failure == null, String.valueOf(server.failure));
        }
    }

    @Test
    void aRefusedTokenIsATokenRefusedThatDoesNotShowTheToken() throws Exception {
        try (FakeServer server = new FakeServer(withToken(TOKEN))) {
            SimRobot.TokenRefused e = assertThrows(SimRobot.TokenRefused.class,
                    () -> new SimRobot("127.0.0.1", server.port(), 5000, "not-the-token-at-all"));
            assertTrue(e.getMessage().contains("refused the token") && e.getMessage().contains("wrong token")
                    && e.getMessage().contains(server.address()), e.getMessage());
            assertFalse(e.getMessage().contains("not-the-token-at-all"), "the token is not shown: " + e.getMessage());
            server.close();
            assertEquals(Arrays.asList("{\"op\": \"hello\", \"token\": \"not-the-token-at-all\"}"), server.requests,
                    "nothing after the refused hello (not even a close)");
        }
    }

    @Test
    void withoutATokenNoHelloIsSent() throws Exception {
        try (FakeServer server = new FakeServer(withToken(TOKEN))) {
            SimRobot r = new SimRobot("127.0.0.1", server.port(), 5000, null);
            IOException e = assertThrows(IOException.class, r::sense);
            assertFalse(e instanceof SimRobot.TokenRefused);
            assertTrue(e.getMessage().contains("needs a token"), e.getMessage());
            r.close();
            server.close();
            assertEquals("{\"op\": \"sense\"}", server.requests.get(0), "the first request is not a hello");
        }
    }

    @Test
    void aHelloThatIsNotAnsweredIsAConnectionFailureNotABadToken() throws Exception {
        try (FakeServer server = new FakeServer((req, i) -> null)) {
            IOException e = assertThrows(IOException.class, () -> new SimRobot("127.0.0.1", server.port(), 5000, TOKEN));
            assertFalse(e instanceof SimRobot.TokenRefused, e.getMessage());
            assertTrue(e.getMessage().contains("closed the connection") && !e.getMessage().contains(TOKEN), e.getMessage());
        }
    }

    @Test
    void addressesAreParsedOrRefused() {
        assertEquals(Arrays.asList("127.0.0.1", 8765), Arrays.asList(SimRobot.parseAddress("127.0.0.1:8765")));
        assertEquals(Arrays.asList("::1", 8765), Arrays.asList(SimRobot.parseAddress("[::1]:8765")));
        for (String bad : new String[] {"localhost", ":80", "host:", "host:x", "host:0", "host:70000"}) {
            assertThrows(IllegalArgumentException.class, () -> SimRobot.parseAddress(bad), bad);
        }
    }
}
