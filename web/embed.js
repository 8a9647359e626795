// The embedding example: logs the events of every <isorig-viewer> on the page.
import { workerStats } from './lib/worker-client.js';
import './lib/element.js';

/** For the tests: every event seen, and the workers started and terminated. */
const events = [];
window.isorigEmbed = { events, workerStats };

const log = document.getElementById('log');
const line = (text, kind) => {
  const li = document.createElement('li');
  li.textContent = text;
  if (kind) li.className = kind;
  log.append(li);
  li.scrollIntoView({ block: 'nearest' });
};

for (const type of ['isorig-progress', 'isorig-skeleton', 'isorig-error']) {
  document.addEventListener(type, (event) => {
    const id = event.target.id || event.target.tagName.toLowerCase();
    const { detail } = event;
    events.push({ type, id, joints: detail?.joints?.length, detail: typeof detail === 'string' ? detail : undefined });
    if (type === 'isorig-progress') line(`${id}: ${detail}`);
    else if (type === 'isorig-error') line(`${id}: error: ${detail}`, 'error');
    else line(`${id}: skeleton with ${detail.joints.length} joints in ${Math.round(detail.timings.total)} ms`, 'skeleton');
  });
}
