// The page's reading of the core's confidence: tiers, the doubt warning, counts.
import { describe, expect, it } from 'vitest';
import { DOUBTFUL, SURE, countTiers, offersSwap, splitDoubt, tierOf } from '../../web/lib/confidence.js';

describe('confidence tiers', () => {
  it("split at the core's doubt threshold and at 0.75", () => {
    expect(DOUBTFUL).toBe(0.5);
    expect(tierOf(1)).toBe('sure');
    expect(tierOf(SURE)).toBe('sure');
    expect(tierOf(0.749)).toBe('unsure');
    expect(tierOf(DOUBTFUL)).toBe('unsure');
    expect(tierOf(0.499)).toBe('doubtful');
    expect(tierOf(0)).toBe('doubtful');
    // No number, no tier (a file written before confidence, or a broken one).
    expect(tierOf(undefined)).toBeNull();
    expect(tierOf(Number.NaN)).toBeNull();
    expect(tierOf('0.9')).toBeNull();
  });

  it('count the joints in each tier', () => {
    expect(countTiers({ a: 1, b: 0.6, c: 0.1, d: 0.2, e: null })).toEqual({ sure: 1, unsure: 1, doubtful: 2 });
    expect(countTiers(undefined)).toEqual({ sure: 0, unsure: 0, doubtful: 0 });
  });

  it("find the core's doubt warning among the others, keeping their order", () => {
    const doubt = 'the skeleton is doubtful (confidence 0.23): the two arms differ in girth by 43 %; check the arms';
    expect(splitDoubt(['first', doubt, 'last'])).toEqual({ doubt, others: ['first', 'last'] });
    expect(splitDoubt(['first'])).toEqual({ doubt: null, others: ['first'] });
    expect(splitDoubt([])).toEqual({ doubt: null, others: [] });
    const trunk = "the trunk's joints are doubtful (confidence 0.00): the head comes out 41 % of the length";
    expect(splitDoubt(['first', trunk])).toEqual({ doubt: trunk, others: ['first'] });
  });
});

describe('offersSwap', () => {
  it('offers the swap only where the doubt says the sides may be swapped', () => {
    // As the core words it (confidence.rs, Assessment::warning).
    expect(offersSwap("the skeleton is doubtful (confidence 0.40): its feet do not show which way it faces (read from their tips and from their toes, they point opposite ways), so its left and right may be swapped; check which side is which (Swap left and right in the page, or --swap-sides, mends it)")).toBe(true);
    expect(offersSwap('the skeleton is doubtful (confidence 0.21): the two legs differ in length by 25 %; check the legs')).toBe(false);
    expect(offersSwap(null)).toBe(false);
  });
});
