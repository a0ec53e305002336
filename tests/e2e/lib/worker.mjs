// Runs engine jobs in a fresh web worker of the served dashboard (the same worker.js the app's pool starts),
// one after the other, and returns the replies (each with the worker-measured elapsed_ms). For benchmarks.
export async function runJobsInWorker(page, jobs) {
  return page.evaluate(async (jobs) => {
    const base = document.baseURI;
    const loader = `importScripts(${JSON.stringify(new URL('worker.js', base).href)}); wasm_bindgen(${JSON.stringify(new URL('worker_bg.wasm', base).href)});`;
    const worker = new Worker(URL.createObjectURL(new Blob([loader], { type: 'text/javascript' })));
    const next = () => new Promise((ok) => { worker.onmessage = (e) => ok(e.data); });
    if ((await next()) !== 'ready') throw new Error('worker did not start');
    const replies = [];
    for (const [i, job] of jobs.entries()) {
      worker.postMessage(JSON.stringify({ id: i + 1, job }));
      // A reply is its JSON text, or [text, Float64Array] when large numbers travel beside it.
      const data = await next();
      const reply = JSON.parse(Array.isArray(data) ? data[0] : data);
      if (!reply.result.Ok) throw new Error(JSON.stringify(reply.result));
      replies.push(reply);
    }
    worker.terminate();
    return replies;
  }, jobs);
}
