// Play a glTF file's animation in three.js (npm package three, GLTFLoader and AnimationMixer,
// as a web page would) and print, at each time asked for, every node's local rotation and
// every mesh's morph-target influences, as JSON: one entry per glTF node, in the file's order.
// Usage: node play_gltf.mjs NODE_MODULES_FOLDER FILE.glb TIME...
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const [modules, file, ...times] = process.argv.slice(2);
const three = path.join(path.resolve(modules), 'three');
const THREE = await import(pathToFileURL(path.join(three, 'build', 'three.module.js')));
const { GLTFLoader } = await import(
  pathToFileURL(path.join(three, 'examples', 'jsm', 'loaders', 'GLTFLoader.js')));

const data = await readFile(file);
const gltf = await new GLTFLoader().parseAsync(
  data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength), '');
// three.js strips dots from node names; the parser's cache maps glTF node i to its object.
const names = gltf.parser.json.nodes.map(n => n.name);
const objects = await Promise.all(names.map((_, i) => gltf.parser.getDependency('node', i)));
const mixer = new THREE.AnimationMixer(gltf.scene);
// Played once and held at its end (the default repeat would show the first frame at the
// end), from its start for every time asked for (a clamped action stays paused otherwise).
const actions = gltf.animations.map(clip => {
  const action = mixer.clipAction(clip);
  action.setLoop(THREE.LoopOnce);
  action.clampWhenFinished = true;
  return action;
});
const out = {
  clips: gltf.animations.map(c => ({ name: c.name, duration: c.duration, tracks: c.tracks.length })),
  frames: [],
};
for (const time of times.map(Number)) {
  for (const action of actions) action.reset().play();
  mixer.setTime(time);
  const nodes = objects.map((object, i) => {
    const node = { name: names[i], rotation: object.quaternion.toArray() };
    // A mesh of several primitives loads as a group of meshes sharing the influences.
    const mesh = gltf.parser.json.nodes[i].mesh === undefined ? null
      : object.isMesh ? object : object.children.find(c => c.isMesh);
    if (mesh && mesh.morphTargetInfluences) node.influences = Array.from(mesh.morphTargetInfluences);
    return node;
  });
  out.frames.push({ time, nodes });
}
console.log(JSON.stringify(out));
