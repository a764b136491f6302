// Unit test of the browser's condition evaluator (web/static/js/condition.js), which marks the
// parts of a waited-on condition true or false from the pushed values.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const src = process.env.GRADEFLOW_SOURCE || path.resolve(import.meta.dirname, '..', '..');
const { evaluate, scopeOf } = await import(
  pathToFileURL(path.join(src, 'web', 'static', 'js', 'condition.js')).href);

const tags = { x1: { value: 8.97 }, x2: { value: 12 }, 'LC1.alarm': { value: 0 }, 'LC1.sp': { value: 7 } };
const steps = new Map([['Grade_A', { active: true, since: 12.5 }], ['Change', { active: false }]]);
const scope = scopeOf(tags, { count: 2 }, steps);

test('operators and precedence follow the expression language', () => {
  assert.equal(evaluate('abs(x1 - 9) < 0.05', scope), true);
  assert.equal(evaluate('abs(x1 - 9) < 0.01', scope), false);
  assert.equal(evaluate('not (LC1.alarm or x2 > 13)', scope), true);
  assert.equal(evaluate('!LC1.alarm && x2 >= 12', scope), true);
  assert.equal(evaluate('a_missing_tag > 1 or true', scope), null);
  assert.equal(evaluate('2^3^2 == 512 and -2^2 == -4', scope), true);
  assert.equal(evaluate('7 - 6 / 3 * 2 == 3 and 10 - 4 - 3 == 3', scope), true);
  assert.equal(evaluate('count == 2 ? x1 > 8 : false', scope), true);
  assert.equal(evaluate('clamp(LC1.sp, 0, 5) == 5 and max(1, 2, 3) == 3 and if(0, 1, 2) == 2', scope), true);
});

test('step attributes come from the active steps', () => {
  assert.equal(evaluate('Grade_A.t >= 10', scope), true);
  assert.equal(evaluate('Grade_A.t >= 20', scope), false);
  assert.equal(evaluate('Grade_A.x and not Change.x', scope), true);
  assert.equal(evaluate('Change.t > 1', scope), null); // time of an inactive step is not pushed
});

test('malformed text is unknown, not an exception', () => {
  assert.equal(evaluate('x1 >', scope), null);
  assert.equal(evaluate('constructor(1)', scope), null);
  assert.equal(evaluate('x1 $ 2', scope), null);
});
