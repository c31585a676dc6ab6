// N Foxglove clients that subscribe to every channel of a live server and
// count what they receive (load for tools/live_tick_stats.sh):
//   node load_clients.mjs URL N SECONDS
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;
const [url, n, seconds] = process.argv.slice(2);
const page = new URL(url);
const counts = [];
for (let i = 0; i < Number(n); i++) {
  const ws = new WebSocket(`ws://127.0.0.1:${page.port}/?token=${page.searchParams.get("token")}`, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  counts.push(0);
  client.on("advertise", (chs) => chs.forEach((c) => client.subscribe(c.id)));
  client.on("message", () => counts[i]++);
  client.on("error", () => {});
}
setTimeout(() => {
  console.log(`clients received ${counts.join(" ")} messages`);
  process.exit(0);
}, Number(seconds) * 1000);
