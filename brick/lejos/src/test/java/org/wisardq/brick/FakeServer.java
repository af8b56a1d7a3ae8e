package org.wisardq.brick;

import java.io.BufferedReader;
import java.io.IOException;
import java.io.InputStreamReader;
import java.io.OutputStream;
import java.net.InetAddress;
import java.net.ServerSocket;
import java.net.Socket;
import java.nio.charset.StandardCharsets;
import java.util.ArrayList;
import java.util.Collections;
import java.util.List;
import java.util.Map;

/**
 * A tiny stand-in for {@code wisardq serve} on 127.0.0.1 (one connection, JSON lines), so the
 * sim client is tested without the Python server. The handler turns each request into a reply
 * line (null = hang up); after an {"ok": false} reply to a hello it hangs up, as a server with a
 * token does.
 */
final class FakeServer implements AutoCloseable {
    interface Handler {
        String reply(Map<String, Object> request, int index);
    }

    private final ServerSocket server;
    private final Thread thread;
    final List<String> requests = Collections.synchronizedList(new ArrayList<String>());
    volatile Throwable failure;

    FakeServer(final Handler handler) throws IOException {
        server = new ServerSocket(0, 1, InetAddress.getLoopbackAddress());
        server.setSoTimeout(20000);
        thread = new Thread(new Runnable() {
            @Override
            public void run() {
                try (Socket s = server.accept()) {
                    s.setSoTimeout(20000);
                    BufferedReader in = new BufferedReader(new InputStreamReader(s.getInputStream(), StandardCharsets.UTF_8));
                    OutputStream out = s.getOutputStream();
                    String line;
                    int n = 0;
                    while ((line = in.readLine()) != null) {
                        requests.add(line);
                        @SuppressWarnings("unchecked")
                        Map<String, Object> req = (Map<String, Object>) Json.parse(line);
                        String reply = handler.reply(req, n++);
                        if (reply == null) {
                            return;
                        }
                        out.write((reply + "\n").getBytes(StandardCharsets.UTF_8));
                        out.flush();
                        if ("close".equals(req.get("op"))) {
                            return;
                        }
                        if ("hello".equals(req.get("op")) && Boolean.FALSE.equals(Vectors.obj(Json.parse(reply)).get("ok"))) {
                            return; // like wisardq serve: a refused hello ends the connection
                        }
                    }
                } catch (Throwable t) {
                    failure = t;
                }
            }
        }, "fake-wisardq-serve");
        thread.setDaemon(true);
        thread.start();
    }

    int port() {
        return server.getLocalPort();
    }

    String address() {
        return "127.0.0.1:" + port();
    }

    @Override
    public void close() throws Exception {
        server.close();
        thread.join(20000);
    }

    /** A world that replays a vector: sense -> readings in order, act -> hits[i] when forward. */
    static Handler replaying(final Replay r) {
        return new Handler() {
            int senses, acts;

            @Override
            public String reply(Map<String, Object> req, int index) {
                Object op = req.get("op");
                if ("sense".equals(op)) {
                    EV3Reading x = r.readings.get(senses++);
                    return "{\"ok\": true, \"reading\": {\"distance_cm\": " + Json.number(x.distanceCm)
                            + ", \"touch_left\": " + x.touchLeft + ", \"touch_right\": " + x.touchRight + "}}";
                }
                if ("act".equals(op)) {
                    boolean forward = Vectors.i(req.get("action")) == 0;
                    boolean hit = forward && r.hits.get(acts++);
                    if (!forward) {
                        acts++;
                    }
                    return "{\"ok\": true, \"hit\": " + hit + ", \"moved_m\": " + (forward && !hit ? "0.03" : "0.0") + "}";
                }
                if ("close".equals(op) || "hello".equals(op)) {
                    return "{\"ok\": true}";
                }
                return "{\"ok\": false, \"error\": \"unknown op\"}";
            }
        };
    }
}
