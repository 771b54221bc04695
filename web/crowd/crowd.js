// Shared by the crowd pages (web/crowd/): the shipped performer and one contact motion as the
// source, the shipped characters as a cast that the crowd cycles through, one Retargeter per
// character. Works on the main thread and in a module Web Worker (fetch + egomap.js only).

export const CAST = ['child', 'alien', 'bighead', 'longarms', 'woman', 'performer'];

async function bytes(url) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
  return new Uint8Array(await response.arrayBuffer());
}

/** Loads the source, its clip and every cast character into `egomap`. */
export async function loadCrowdAssets(egomap, motion = 'clapping') {
  const sourceAsset = egomap.loadAsset(await bytes('/assets/characters/performer.glb'), '',
    'performer.glb');
  const source = egomap.buildCharacter(sourceAsset, { name: 'performer' });
  const motionAsset = egomap.loadAsset(await bytes(`/assets/motions/${motion}.glb`), '',
    `${motion}.glb`);
  const clip = egomap.remapClip(motionAsset, 0, source);
  const cast = [];
  for (const name of CAST) {
    const asset = egomap.loadAsset(await bytes(`/assets/characters/${name}.glb`), '', name);
    cast.push({ name, asset, character: egomap.buildCharacter(asset, { name }) });
  }
  const owned = [sourceAsset, source, motionAsset, clip,
    ...cast.flatMap((c) => [c.character, c.asset])];
  return { source, clip, cast, delete: () => owned.forEach((o) => o.delete()) };
}

/** Retargeters for characters first .. first+count-1 of the crowd (character i plays CAST[i % 6]). */
export function createCrowd(egomap, assets, first, count, options = {}) {
  const crowd = [];
  for (let i = first; i < first + count; i++) {
    const member = assets.cast[i % assets.cast.length];
    crowd.push({ index: i, name: member.name,
      retargeter: egomap.createRetargeter(assets.source, member.character,
        { debug: false, ...options }) });
  }
  return crowd;
}

/** One crowd frame: every character samples the clip at time t and retargets it. */
export function retargetCrowd(crowd, clip, t) {
  for (const { retargeter } of crowd) {
    retargeter.sampleClip(clip, t);
    retargeter.retarget();
  }
}
