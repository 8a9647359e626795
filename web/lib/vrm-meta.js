// The `meta` of a VRM 1.0 file the core wrote: who made the avatar and what
// others may do with it, as the user fills it in. Only the JSON chunk's
// `extensions.VRMC_vrm.meta` changes; the mesh, skin and bones stay as written.
import { parseGlb, writeGlb } from './bake.js';

/** The values VRM 1.0 allows for each licence field (vrm-specification, VRMC_vrm meta). */
export const CHOICES = {
  avatarPermission: ['onlyAuthor', 'onlySeparatelyLicensedPerson', 'everyone'],
  commercialUsage: ['personalNonProfit', 'personalProfit', 'corporation'],
  creditNotation: ['required', 'unnecessary'],
  modification: ['prohibited', 'allowModification', 'allowModificationRedistribution'],
};

/** The text fields, with the longest each may be (a name is a line, not a file). */
const TEXT = { name: 200, version: 100, copyrightInformation: 500, contactInformation: 500, otherLicenseUrl: 500 };

/** VRM 1.0's own licence, the one `licenseUrl` names (three-vrm accepts no other). */
export const VRM_LICENSE = 'https://vrm.dev/licenses/1.0/';

/**
 * `meta` as the user gave it, checked: a list of what is wrong (in words),
 * empty when it can be written. `meta.authors` is a list of names or one
 * string of names separated by commas.
 */
export function checkMeta(meta) {
  const problems = [];
  if (!String(meta.name ?? '').trim()) problems.push('the avatar needs a name');
  if (authorsOf(meta).length === 0) problems.push('the avatar needs at least one author');
  for (const [field, max] of Object.entries(TEXT)) {
    if (meta[field] !== undefined && String(meta[field]).length > max) {
      problems.push(`${field} is longer than ${max} characters`);
    }
  }
  if (meta.otherLicenseUrl && !/^https?:\/\/\S+$/.test(meta.otherLicenseUrl)) {
    problems.push('the other licence URL must start with http:// or https://');
  }
  for (const [field, allowed] of Object.entries(CHOICES)) {
    if (meta[field] !== undefined && !allowed.includes(meta[field])) {
      problems.push(`${field} must be one of ${allowed.join(', ')}`);
    }
  }
  return problems;
}

function authorsOf(meta) {
  const list = Array.isArray(meta.authors) ? meta.authors : String(meta.authors ?? '').split(',');
  return list.map((a) => String(a).trim()).filter(Boolean);
}

/**
 * The VRM file `glb` (Uint8Array) with its meta set from `meta`; fields not
 * given keep what the core wrote. Throws an Error in words if the file is
 * not a VRM 1.0 file or the meta is not valid (see [`checkMeta`]).
 */
export function withVrmMeta(glb, meta) {
  const problems = checkMeta(meta);
  if (problems.length > 0) throw new Error(problems.join('; '));
  const { json, bin } = parseGlb(glb);
  const vrm = json.extensions?.VRMC_vrm;
  if (!vrm || vrm.specVersion !== '1.0') throw new Error('the file is not a VRM 1.0 file (no VRMC_vrm 1.0 extension)');
  const out = { ...vrm.meta };
  for (const field of Object.keys(TEXT)) {
    if (meta[field] !== undefined) out[field] = String(meta[field]).trim();
  }
  out.authors = authorsOf(meta);
  for (const field of Object.keys(CHOICES)) {
    if (meta[field] !== undefined) out[field] = meta[field];
  }
  if (meta.allowRedistribution !== undefined) out.allowRedistribution = Boolean(meta.allowRedistribution);
  out.licenseUrl = VRM_LICENSE;
  // Empty optional text is left out rather than written as "".
  for (const field of ['copyrightInformation', 'contactInformation', 'otherLicenseUrl']) {
    if (out[field] === '') delete out[field];
  }
  vrm.meta = out;
  return writeGlb(json, bin);
}
