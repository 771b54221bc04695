// Retargeting through WebAssembly: the same clip retargeted natively (the CLI's --report) and in
// WASM agree within 1e-5 m; the per-frame views are preallocated; the debug data has the shapes
// the page draws; a retargeted clip written as glb loads back.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, readFileSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { loadEgomap, readBytes, runCli, nativeCli, retargetCase, forwardKinematics } from
  './helpers.mjs';

const which = retargetCase();
const TOLERANCE = 1e-5;

async function setup(mode, debug, methodOptions = {}) {
  const egomap = await loadEgomap();
  const sourceAsset = egomap.loadAsset(readBytes(which.source), '', which.source);
  const targetAsset = egomap.loadAsset(readBytes(which.target), '', which.target);
  const source = egomap.buildCharacter(sourceAsset, { name: 'source' });
  const target = egomap.buildCharacter(targetAsset, { name: 'target' });
  let clip;
  if (which.motion) {
    const motion = egomap.loadAsset(readBytes(which.motion), '', which.motion);
    clip = egomap.remapClip(motion, 0, source);
    motion.delete();
  } else {
    clip = sourceAsset.clip(0);
  }
  const retargeter = egomap.createRetargeter(source, target, { mode, debug, ...methodOptions });
  const cleanup = () => {
    retargeter.delete();
    clip.delete();
    source.delete();
    target.delete();
    sourceAsset.delete();
  };
  return { egomap, sourceAsset, targetAsset, source, target, clip, retargeter, cleanup };
}

function nativeReport(mode, flags = []) {
  const dir = mkdtempSync(join(tmpdir(), 'egomap-agree-'));
  const args = ['retarget', '--source', which.source, '--target', which.target, '--mode', mode,
    '--out', join(dir, 'out.glb'), '--report', join(dir, 'report.json'), ...flags];
  if (which.motion) args.push('--motion', which.motion);
  const r = runCli(args);
  assert.equal(r.status, 0, r.stderr);
  return { report: JSON.parse(readFileSync(join(dir, 'report.json'), 'utf8')),
    glb: join(dir, 'out.glb') };
}

// The method options reach the core the same way natively (CLI flags) and in WASM (options).
const AGREEMENT_CASES = [
  { mode: 'egocentric', name: 'egocentric', flags: [], options: {} },
  { mode: 'baseline', name: 'baseline', flags: [], options: {} },
  { mode: 'egocentric', name: 'egocentric without the surface gap', flags: ['--no-surface-gap'],
    options: { surfaceGap: false } },
  { mode: 'egocentric', name: 'egocentric without trunk clearance',
    flags: ['--no-trunk-clearance'], options: { trunkClearance: false } },
  { mode: 'egocentric', name: 'egocentric without contact anchoring',
    flags: ['--no-contact-anchor'], options: { contactAnchor: false } },
  { mode: 'egocentric', name: 'egocentric without the arm pair refinement',
    flags: ['--no-arm-pair'], options: { armPair: false } },
  { mode: 'egocentric', name: 'egocentric with full pass steps', flags: ['--pass-step', '1'],
    options: { passStep: 1 } },
  // The importance cutoff (docs/choices.md "Importance cutoff") is the default; both spelled out,
  // so that this stays covered whatever the default.
  { mode: 'egocentric', name: 'egocentric with the importance cutoff',
    flags: ['--importance-cutoff', '1e-4'], options: { importanceCutoff: 1e-4 } },
  { mode: 'egocentric', name: 'egocentric with the exact blend (no importance cutoff)',
    flags: ['--importance-cutoff', '0'], options: { importanceCutoff: 0 } },
  // The hands' and feet's own extent (docs/choices.md "Hands and feet on the skin"): EffectorExtent
  // in the coordinates, the denormalisation's radii and crossing floor, and the contact anchor.
  { mode: 'egocentric', name: 'egocentric with the effector extent',
    flags: ['--effector-extent'], options: { effectorExtent: true } },
];
for (const { mode, name, flags, options } of AGREEMENT_CASES) {
  test(`native and WASM ${name} retargeting agree within 1e-5`,
    { skip: !which ? 'no character/motion available' : !existsSync(nativeCli) ?
      `native CLI missing at ${nativeCli} (run scripts/test.d/10-native.sh)` : false },
    async () => {
      const { report } = nativeReport(mode, flags);
      const c = await setup(mode, false, options);
      try {
        const { clip, retargeter: r, target } = c;
        assert.equal(clip.frameCount, report.frames);
        // Every joint within 1e-5 m. Mid joints (elbow, knee) come from the swivel angle; the
        // limb IK computes arc half-angles with atan2 (well conditioned) and the mid circle's
        // radius from the soft reach's shortfall (not l1^2 - along^2, rounding noise near full
        // extension), so the 1-ulp libm differences between glibc (native) and musl (wasm) stay
        // far below 1e-5 (measured ~1e-7).
        const MID = new Set(['leftLowerArm', 'rightLowerArm', 'leftLowerLeg', 'rightLowerLeg']);
        let worst = 0;
        let worstMid = 0;
        let compared = 0;
        for (let f = 0; f < clip.frameCount; f++) {
          r.sampleClip(clip, f / clip.frameRate);
          r.retarget();
          const world = forwardKinematics(target.parents, r.targetLocalRotations,
            r.targetLocalTranslations, r.targetLocalScales);
          for (const [bone, track] of Object.entries(report.positionsWorld)) {
            const joint = target.resolvedJoints[bone];
            assert.ok(joint !== undefined, `no joint for ${bone}`);
            for (let k = 0; k < 3; k++) {
              const d = Math.abs(world[16 * joint + 12 + k] - track[f][k]);
              if (MID.has(bone)) worstMid = Math.max(worstMid, d);
              else worst = Math.max(worst, d);
              compared++;
            }
          }
        }
        assert.ok(compared > 0);
        assert.ok(worst <= TOLERANCE, `largest difference ${worst} m over ${compared} values`);
        assert.ok(worstMid <= TOLERANCE, `largest mid-joint difference ${worstMid} m`);
      } finally {
        c.cleanup();
        c.targetAsset.delete();
      }
    });
}

// The agreement with the extent above covers it only if the extent changes the motion on this
// case: the CLI's hands with and without it, apart by more than the agreement's tolerance.
test('the effector extent moves the hands on the agreement case',
  { skip: !which ? 'no character/motion available' : !existsSync(nativeCli) ?
    `native CLI missing at ${nativeCli} (run scripts/test.d/10-native.sh)` : false },
  () => {
    const plain = nativeReport('egocentric').report;
    const extent = nativeReport('egocentric', ['--effector-extent']).report;
    let largest = 0;
    for (const bone of ['leftHand', 'rightHand']) {
      assert.ok(plain.positionsWorld[bone] && extent.positionsWorld[bone], `no ${bone} track`);
      plain.positionsWorld[bone].forEach((p, f) => {
        const q = extent.positionsWorld[bone][f];
        largest = Math.max(largest, Math.hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]));
      });
    }
    assert.ok(largest > 1e-3, `the extent moves the hands by only ${largest} m`);
  });

test('the CLI rejects a pass step outside (0, 1] and names it',
  { skip: !which ? 'no character/motion available' : !existsSync(nativeCli) ?
    `native CLI missing at ${nativeCli}` : false }, () => {
    const dir = mkdtempSync(join(tmpdir(), 'egomap-step-'));
    for (const step of ['0', '1.5', 'half']) {
      const r = runCli(['retarget', '--source', which.source, '--target', which.target,
        '--out', join(dir, 'out.glb'), '--pass-step', step]);
      assert.equal(r.status, 1, `--pass-step '${step}'`);
      assert.match(r.stderr, /--pass-step must be a number in \(0, 1\]/);
      assert.ok(!existsSync(join(dir, 'out.glb')), 'no partial output');
    }
  });

test('whole-clip retargeting in WASM equals the per-frame path and survives a glb round trip',
  { skip: !which }, async () => {
    const c = await setup('egocentric', false);
    try {
      const { egomap, clip, retargeter: r, target, targetAsset } = c;
      const out = r.retargetClip(clip);
      assert.equal(out.frameCount, clip.frameCount);
      const glb = egomap.writeGlb(targetAsset, [out]);
      out.delete();
      assert.ok(glb instanceof Uint8Array && glb.length > 20);
      assert.equal(new TextDecoder().decode(glb.subarray(0, 4)), 'glTF');
      const back = egomap.loadAsset(glb, 'glb', 'written.glb');
      try {
        assert.equal(back.jointCount, targetAsset.jointCount);
        assert.deepEqual(back.jointNames, targetAsset.jointNames);
        assert.equal(back.clips.length, 1);
        let worst = 0;
        for (const f of [0, Math.floor(clip.frameCount / 2), clip.frameCount - 1]) {
          r.sampleClip(clip, f / clip.frameRate);
          r.retarget();
          const direct = forwardKinematics(target.parents, r.targetLocalRotations,
            r.targetLocalTranslations, r.targetLocalScales);
          back.sampleClip(0, f / clip.frameRate);
          const written = forwardKinematics(back.parents, back.localRotations,
            back.localTranslations, back.localScales);
          for (const joint of Object.values(target.resolvedJoints)) {
            for (let k = 12; k < 15; k++) {
              worst = Math.max(worst, Math.abs(direct[16 * joint + k] - written[16 * joint + k]));
            }
          }
        }
        assert.ok(worst < 1e-4, `written clip differs by ${worst} m`);
      } finally {
        back.delete();
      }
    } finally {
      c.cleanup();
      c.targetAsset.delete();
    }
  });

test('per-frame views are preallocated and the root translation is the hips', { skip: !which },
  async () => {
    const c = await setup('egocentric', true);
    try {
      const { clip, retargeter: r, source, target } = c;
      const views = [r.sourceLocalRotations, r.targetLocalRotations, r.targetRootTranslation];
      assert.equal(r.sourceLocalRotations.length, 4 * source.jointCount);
      assert.equal(r.targetLocalRotations.length, 4 * target.jointCount);
      assert.equal(r.sourceRootJoint, source.humanoid.hips);
      assert.equal(r.targetRootJoint, target.humanoid.hips);
      const rotations = new Float32Array(r.sourceLocalRotations.length);
      for (let f = 0; f < Math.min(clip.frameCount, 20); f++) {
        r.sampleClip(clip, f / clip.frameRate);
        rotations.set(r.sourceLocalRotations);
        const root = Float32Array.from(r.sourceRootTranslation);
        r.retarget(rotations, root);  // copying the same values in gives the same input
        assert.equal(r.targetRootTranslation[0],
          r.targetLocalTranslations[3 * r.targetRootJoint]);
      }
      // Same view objects after many frames: nothing was reallocated.
      assert.equal(views[0], r.sourceLocalRotations);
      assert.equal(views[1], r.targetLocalRotations);
      assert.equal(views[2], r.targetRootTranslation);
      for (let j = 0; j < target.jointCount; j++) {
        const q = r.targetLocalRotations.subarray(4 * j, 4 * j + 4);
        assert.ok(Math.abs(Math.hypot(...q) - 1) < 1e-3, `target joint ${j}`);
      }
      assert.throws(() => r.retarget(new Float32Array(3)), /expected/);
      assert.throws(() => { r.mode = 'sideways'; }, /unknown retarget mode 'sideways'/);
      // The core's option check reaches JS as an Error with its message.
      for (const passStep of [0, 1.5, 'half'])
        assert.throws(() => c.egomap.createRetargeter(c.source, target, { passStep }),
          /passStep must be in \(0, 1\]/);
    } finally {
      c.cleanup();
      c.targetAsset.delete();
    }
  });

test('debug views: reference points, 48 planes, 8 targets, posed surfaces', { skip: !which },
  async () => {
    const c = await setup('egocentric', true);
    try {
      const { egomap, clip, retargeter: r } = c;
      r.sampleClip(clip, 0.5 * clip.duration);
      r.retarget();
      const d = r.debug();
      assert.ok(d.referencePointCount > 0);
      const rp = d.referencePoints;
      assert.equal(rp.importance.length, d.referencePointCount);
      assert.equal(rp.targetWorld.length, 3 * d.referencePointCount);
      const perJoint = new Float64Array(8);
      for (let i = 0; i < d.referencePointCount; i++) {
        assert.ok(rp.joint[i] >= 0 && rp.joint[i] < 8);
        assert.ok(rp.element[i] >= 0 && rp.element[i] < egomap.trunkTriangles.length / 3 + 8);
        assert.ok(Number.isFinite(rp.importance[i]) && rp.importance[i] >= 0);
        perJoint[rp.joint[i]] += rp.importance[i];
      }
      // Normalised importance: each joint's weights sum to 1 (METHOD.md section 3).
      for (let j = 0; j < 8; j++) {
        if (perJoint[j] > 0) assert.ok(Math.abs(perJoint[j] - 1) < 1e-3, `joint ${j}: ${perJoint[j]}`);
      }
      assert.equal(d.planeCount, 48);
      for (let i = 0; i < 48; i++) {
        const n = d.planes.normalWorld.subarray(3 * i, 3 * i + 3);
        assert.ok(Math.abs(Math.hypot(...n) - 1) < 1e-3 || Math.hypot(...n) === 0);
        assert.ok(d.planes.sigma[i] >= 0, `sigma ${d.planes.sigma[i]}`);
      }
      for (const v of d.targetPositionWorld) assert.ok(Number.isFinite(v));
      for (const s of [d.sourceSurface, d.targetSurface]) {
        assert.equal(s.trunkVerticesWorld.length, 3 * egomap.trunkVertexCount);
        for (let i = 0; i < 8; i++) assert.ok(s.capsuleRadius[i] > 0);
      }
      // The same views come back while the counts do not change.
      assert.equal(r.debug(), d);
    } finally {
      c.cleanup();
      c.targetAsset.delete();
    }
  });

test('contact metrics: retargeting a character onto itself keeps every contact', { skip: !which },
  async () => {
    const egomap = await loadEgomap();
    const asset = egomap.loadAsset(readBytes(which.source), '', which.source);
    const character = egomap.buildCharacter(asset, { name: 'self' });
    let clip;
    if (which.motion) {
      const motion = egomap.loadAsset(readBytes(which.motion), '', which.motion);
      clip = egomap.remapClip(motion, 0, character);
      motion.delete();
    } else {
      clip = asset.clip(0);
    }
    const r = egomap.createRetargeter(character, character, { mode: 'egocentric', debug: false });
    try {
      let contacts = 0;
      let skinContacts = 0;
      for (let f = 0; f < clip.frameCount; f += 3) {
        r.sampleClip(clip, f / clip.frameRate);
        r.retarget();
        // Without the skin measure: the same crude metrics, and skin keeps the previous frame's.
        const previousSkin = r.contactMetrics({ skin: false }).skin.contacts;
        const crudeMean = r.contactMetrics({ skin: false }).meanContactError;
        assert.equal(r.contactMetrics({ skin: false }).skin.contacts, previousSkin);
        const m = r.contactMetrics();
        assert.equal(m.meanContactError, crudeMean);
        assert.ok(m.contactCount >= 0 && m.contactCount <= 8);
        assert.ok(m.maxContactError >= 0 && Number.isFinite(m.maxContactError));
        // On the skins (docs/evaluation.md "Contact on the skin"): onto itself every source
        // contact is measured and kept (the joints move by under 2 mm).
        assert.ok(m.skin.contacts >= 0 && m.skin.measured === m.skin.contacts);
        assert.equal(m.skin.kept, m.skin.measured, `frame ${f}: skin`);
        assert.equal(m.skin.sourceIsSkin, m.skin.targetIsSkin);
        skinContacts += m.skin.contacts;
        if (m.contactCount > 0) {
          contacts++;
          // Source = target gives the source motion back (METHOD.md section 8 identity).
          // Measured up to 1.0e-3 (1.8 mm on 1.75 m): the blend of candidates is not exactly the
          // source joint; 5e-3 still catches a wrong surface or a mirrored element.
          assert.ok(m.meanContactError < 5e-3, `frame ${f}: ${m.meanContactError}`);
          assert.equal(r.contactError(), m.meanContactError);
        } else {
          assert.equal(m.meanContactError, null);
        }
      }
      // The shipped motions are contact-rich by construction.
      if (which.motion) assert.ok(contacts > 0, 'no contact in a shipped motion');
      if (which.motion) assert.ok(skinContacts > 0, 'no skin contact in a shipped motion');
    } finally {
      r.delete();
      clip.delete();
      character.delete();
      asset.delete();
    }
  });
