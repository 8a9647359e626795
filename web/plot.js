// The profile of one limb along its centreline (the paper's Fig. 5): the
// centreline angle and the circularity of each section, from the tip towards
// the body, with the chosen joints marked.

const ANGLE = '#58a6ff';
const CIRC = '#f0a040';

/**
 * debug: the worker's `debug` (profiles rows [level, angle_deg, circularity, perimeter],
 * joint_rows, joint_rules, body_length); limb: 'arm_l' etc.; threshold: the angle threshold
 * (degrees). Each chosen joint is labelled with the rule that placed it (`knee_l: Waist`).
 */
export function drawProfile(canvas, debug, limb, threshold) {
  const dpr = window.devicePixelRatio || 1;
  const width = canvas.clientWidth || 300;
  const height = canvas.clientHeight || 160;
  canvas.width = Math.round(width * dpr);
  canvas.height = Math.round(height * dpr);
  const g = canvas.getContext('2d');
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.clearRect(0, 0, width, height);
  g.font = '11px system-ui, sans-serif';
  const rows = debug?.profiles?.find(([name]) => name === limb)?.[1] ?? [];
  if (rows.length < 2) {
    g.fillStyle = '#9aa4b2';
    g.fillText('no profile for this limb', 10, height / 2);
    return;
  }
  const pad = { left: 34, right: 18, top: 16, bottom: 30 };
  const w = width - pad.left - pad.right;
  const h = height - pad.top - pad.bottom;
  const scale = debug.body_length > 0 ? debug.body_length : 1;
  const xs = rows.map((r) => r[0] / scale);
  const x0 = Math.min(...xs);
  const x1 = Math.max(...xs);
  const x = (v) => pad.left + ((v - x0) / (x1 - x0 || 1)) * w;
  const angleLo = Math.min(90, ...rows.map((r) => r[1]).filter(Number.isFinite));
  const ya = (deg) => pad.top + (1 - (deg - angleLo) / (180 - angleLo)) * h;
  const yc = (c) => pad.top + (1 - c) * h;

  // Axes and grid.
  g.strokeStyle = '#3a414c';
  g.lineWidth = 1;
  g.strokeRect(pad.left, pad.top, w, h);
  g.fillStyle = ANGLE;
  g.textAlign = 'right';
  g.fillText('180°', pad.left - 3, ya(180) + 4);
  g.fillText(`${Math.round(angleLo)}°`, pad.left - 3, ya(angleLo));
  g.fillStyle = CIRC;
  g.textAlign = 'left';
  g.fillText('1', pad.left + w + 4, yc(1) + 4);
  g.fillText('0', pad.left + w + 4, yc(0) + 4);
  g.fillStyle = '#9aa4b2';
  g.textAlign = 'center';
  g.fillText('distance from the tip (body lengths)', pad.left + w / 2, height - 4);
  g.textAlign = 'left';
  g.fillText(`${x0.toFixed(2)} tip`, pad.left, pad.top + h + 13);
  g.textAlign = 'right';
  g.fillText(`${x1.toFixed(2)}`, pad.left + w, pad.top + h + 13);

  // The threshold above which a joint counts as unbent.
  g.setLineDash([4, 3]);
  g.strokeStyle = '#58a6ff80';
  g.beginPath();
  g.moveTo(pad.left, ya(threshold));
  g.lineTo(pad.left + w, ya(threshold));
  g.stroke();
  g.setLineDash([]);

  const curve = (colour, value) => {
    g.strokeStyle = colour;
    g.lineWidth = 1.6;
    g.beginPath();
    rows.forEach((r, i) => {
      const px = x(xs[i]);
      const py = value(r);
      if (i === 0) g.moveTo(px, py);
      else g.lineTo(px, py);
    });
    g.stroke();
  };
  curve(ANGLE, (r) => ya(r[1]));
  curve(CIRC, (r) => yc(r[2]));

  // The chosen joints.
  const marks = debug.joint_rows?.find(([name]) => name === limb)?.[1] ?? [];
  const rules = new Map(debug.joint_rules ?? []);
  g.textAlign = 'center';
  for (const [joint, row] of marks) {
    if (row >= rows.length) continue;
    const px = x(xs[row]);
    g.strokeStyle = '#7dff9a';
    g.lineWidth = 1.2;
    g.beginPath();
    g.moveTo(px, pad.top);
    g.lineTo(px, pad.top + h);
    g.stroke();
    g.fillStyle = '#7dff9a';
    const label = rules.has(joint) ? `${joint}: ${rules.get(joint)}` : joint;
    const half = g.measureText(label).width / 2;
    g.fillText(label, Math.min(Math.max(px, half + 2), width - half - 2), pad.top - 4);
  }

  // Legend.
  g.textAlign = 'left';
  g.fillStyle = ANGLE;
  g.fillText('centreline angle', pad.left + 6, pad.top + h - 18);
  g.fillStyle = CIRC;
  g.fillText('circularity', pad.left + 6, pad.top + h - 6);
}
