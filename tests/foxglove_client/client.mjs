// A Foxglove WebSocket client on the official @foxglove/ws-protocol (and
// @foxglove/rosmsg2-serialization for the CDR payloads), against the bridge, as a third-party
// viewer would be. Run by tests/ros/nodes/test_bridge_control.py:
//
//   node client.mjs CONTROL_URL WATCH_URL
//
// CONTROL_URL: a bridge with --allow-control on a graph with the twin; WATCH_URL: one without.
// It checks, in order: serverInfo's capabilities; the services and parameters listed; a
// parameter set; /clock as the server's time; a tunnel command taken (control) and refused
// (watch); /tunnel/estop called and /safety/status latched. One JSON line per step on stdout;
// exit 0 when every step passed, 1 (with the reason on stderr) otherwise, 2 on bad arguments.
// The server speaks foxglove.sdk.v1: the WebSocket is opened with that subprotocol name.

import rosmsg from "@foxglove/rosmsg";
import serialization from "@foxglove/rosmsg2-serialization";
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";

// (CommonJS packages: their exports through the default import)
const { FoxgloveClient } = wsProtocol;
const { parse } = rosmsg;
const { MessageReader, MessageWriter } = serialization;

const SUBPROTOCOL = "foxglove.sdk.v1";
const PARAM = "/rollwing_sim.tunnel.max_speed";
const [controlUrl, watchUrl] = process.argv.slice(2);
if (!controlUrl || !watchUrl) {
  console.error("usage: node client.mjs CONTROL_URL WATCH_URL");
  process.exit(2);
}
setTimeout(() => fail("timed out after 60 s"), 60_000).unref();

function fail(why) {
  console.error(`foxglove client: ${why}`);
  process.exit(1);
}

function step(name, detail = {}) {
  console.log(JSON.stringify({ step: name, ...detail }));
}

/** A connected client and everything it has been sent. */
function open(url) {
  const ws = new WebSocket(url, [SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const seen = {
    client,
    info: undefined,
    channels: new Map(), // id -> channel
    services: new Map(), // name -> service
    status: [],
    times: [],
    params: new Map(), // request id -> parameters
    responses: new Map(), // call id -> {data} | {failure}
    data: new Map(), // subscription id -> payloads
    waiters: [],
  };
  const poke = () => {
    seen.waiters = seen.waiters.filter((w) => !w());
  };
  client.on("error", (err) => fail(`${url}: ${err.message ?? err}`));
  client.on("serverInfo", (info) => ((seen.info = info), poke()));
  client.on("advertise", (chs) => (chs.forEach((c) => seen.channels.set(c.id, c)), poke()));
  client.on("advertiseServices", (ss) => (ss.forEach((s) => seen.services.set(s.name, s)), poke()));
  client.on("status", (s) => (seen.status.push(s), poke()));
  client.on("time", (t) => (seen.times.push(t.timestamp), poke()));
  client.on("parameterValues", (p) => (seen.params.set(p.id, p.parameters), poke()));
  client.on("serviceCallResponse", (r) => (seen.responses.set(r.callId, { data: r.data }), poke()));
  client.on("serviceCallFailure", (r) => (seen.responses.set(r.callId, { failure: r.message }), poke()));
  client.on("message", (m) => {
    const list = seen.data.get(m.subscriptionId) ?? [];
    list.push(new Uint8Array(m.data.buffer, m.data.byteOffset, m.data.byteLength));
    seen.data.set(m.subscriptionId, list);
    poke();
  });
  return seen;
}

/** Resolves with predicate()'s value once it is truthy (checked on every server message). */
function until(seen, what, predicate, ms = 20_000) {
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`timed out waiting for ${what}`)), ms);
    const check = () => {
      const got = predicate();
      if (got) {
        clearTimeout(timer);
        resolve(got);
        return true;
      }
      return false;
    };
    if (!check()) seen.waiters.push(check);
  });
}

const definitions = (schema) => parse(schema, { ros2: true });
const channelOf = (seen, topic) => [...seen.channels.values()].find((c) => c.topic === topic);

async function subscribe(seen, topic) {
  const ch = await until(seen, `${topic} advertised`, () => channelOf(seen, topic));
  const sub = seen.client.subscribe(ch.id);
  return { sub, reader: new MessageReader(definitions(ch.schema)), ch };
}

async function call(seen, name, request) {
  const svc = await until(seen, `service ${name}`, () => seen.services.get(name));
  const writer = new MessageWriter(definitions(svc.request.schema));
  const callId = Math.floor(Math.random() * 1e9);
  seen.client.sendServiceCallRequest({
    serviceId: svc.id,
    callId,
    encoding: "cdr",
    data: writer.writeMessage(request),
  });
  const got = await until(seen, `an answer from ${name}`, () => seen.responses.get(callId));
  if (got.failure) fail(`${name} failed: ${got.failure}`);
  return new MessageReader(definitions(svc.response.schema)).readMessage(got.data);
}

async function main() {
  const c = open(controlUrl);
  const info = await until(c, "serverInfo", () => c.info);
  for (const cap of ["services", "parameters", "time", "clientPublish"]) {
    if (!info.capabilities.includes(cap)) fail(`no ${cap} in ${info.capabilities}`);
  }
  step("capabilities", { capabilities: info.capabilities });

  const names = ["/tunnel/estop", "/tunnel/reset", "/tunnel/claim", "/sim/reset", "/sim/lock_spring"];
  await until(c, "the services", () => names.every((n) => c.services.has(n)));
  step("services", { services: [...c.services.keys()].filter((n) => names.includes(n)) });

  c.client.getParameters([], "all");
  const all = await until(c, "the parameters", () => c.params.get("all"));
  const before = all.find((p) => p.name === PARAM);
  if (!before) fail(`no ${PARAM} among ${all.length} parameters`);
  step("parameters", { count: all.length, [PARAM]: before.value });

  c.client.setParameters([{ name: PARAM, value: 33.5 }], "set");
  const after = await until(c, "the set's answer", () => c.params.get("set"));
  const value = after.find((p) => p.name === PARAM)?.value;
  if (value !== 33.5) fail(`${PARAM} is ${value} after setting 33.5`);
  step("set parameter", { [PARAM]: value });

  const t0 = c.times.length;
  await until(c, "time messages", () => c.times.length >= t0 + 5);
  const times = c.times.slice(-5);
  if (times.some((t, i) => i > 0 && t < times[i - 1])) fail(`time went back: ${times}`);
  step("time", { latest_ns: String(times[times.length - 1]) });

  const state = await subscribe(c, "/tunnel/state");
  const safety = await subscribe(c, "/safety/status");
  const command = await until(c, "/tunnel/command advertised", () => channelOf(c, "/tunnel/command"));
  const writer = new MessageWriter(definitions(command.schema));
  const out = c.client.advertise({
    topic: "/tunnel/command",
    encoding: "cdr",
    schemaName: "rollwing_msgs/msg/TunnelCommand",
  });
  const msg = {
    header: { stamp: { sec: 0, nanosec: 0 }, frame_id: "" },
    airspeed_setpoint: 7.0,
    controller: "",
    sequence: 0n,
  };
  const taken = () =>
    (c.data.get(state.sub) ?? []).some((d) => state.reader.readMessage(d).airspeed_setpoint === 7.0);
  const resend = setInterval(() => c.client.sendMessage(out, writer.writeMessage(msg)), 300);
  c.client.sendMessage(out, writer.writeMessage(msg));
  await until(c, "the command taken (/tunnel/state)", taken);
  clearInterval(resend);
  step("command taken", { airspeed_setpoint: 7.0 });

  const w = open(watchUrl);
  const winfo = await until(w, "the watch bridge's serverInfo", () => w.info);
  if (winfo.capabilities.includes("clientPublish")) fail("clientPublish without --allow-control");
  try {
    w.client.advertise({ topic: "/tunnel/command", encoding: "cdr", schemaName: "rollwing_msgs/msg/TunnelCommand" });
  } catch (err) {
    step("command refused", { by: "the client library", why: String(err.message ?? err) });
  }
  if (!w.status.length) {
    // (the library sends it; the server answers with an error status)
    const why = await until(w, "a refusal", () => w.status.find((s) => /clientPublish/.test(s.message)));
    step("command refused", { by: "the server", why: why.message });
  }
  w.client.close();

  const resp = await call(c, "/tunnel/estop", {});
  if (!resp.success) fail(`/tunnel/estop: ${resp.message}`);
  const latched = await until(c, "the latched emergency stop", () =>
    (c.data.get(safety.sub) ?? []).map((d) => safety.reader.readMessage(d)).find((s) => s.state === 2),
  );
  step("estop latched", { reason: latched.reason });
  c.client.close();
  process.exit(0);
}

main().catch((err) => fail(err.message ?? String(err)));
