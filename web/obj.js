// Writes a triangle mesh as OBJ text (used by the tests and the demo export).

/** positions: xyz per vertex; indices: three per triangle (0-based). */
export function meshToObj(positions, indices) {
  const lines = [];
  for (let i = 0; i < positions.length; i += 3) {
    lines.push(`v ${positions[i]} ${positions[i + 1]} ${positions[i + 2]}`);
  }
  for (let i = 0; i < indices.length; i += 3) {
    lines.push(`f ${indices[i] + 1} ${indices[i + 1] + 1} ${indices[i + 2] + 1}`);
  }
  return lines.join('\n') + '\n';
}
