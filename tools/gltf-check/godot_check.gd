# Checks a treesway glTF export as Godot 3 (Debian godot3, 3.2) imported it: run by
# godot_import.sh, which writes the project, the import settings and expect.json first.
#   godot3 --path PROJECT -s godot_check.gd
# Checks: one Skeleton per tree with the file's joints as bones, every bone name still of the
# form tree_<i>_<kind>_<n> (Godot renames bones and appends "_2" on a collision), a skinned
# mesh per tree, the clip (name, length, loop flag), and that the AnimationPlayer moves every
# bone (Godot 3's player animates at most 1024 bones per file; more stay at rest).
extends SceneTree

var failures = 0

func check(ok, what):
	if not ok:
		print("godot_check: FAIL: ", what)
		failures += 1

func collect(node, cls, out):
	if node.is_class(cls):
		out.append(node)
	for c in node.get_children():
		collect(c, cls, out)

func _init():
	var f = File.new()
	if f.open("res://expect.json", File.READ) != OK:
		print("godot_check: FAIL: no expect.json")
		quit(1)
		return
	var want = parse_json(f.get_as_text())
	f.close()
	var packed = load("res://" + want["file"])
	if packed == null:
		print("godot_check: FAIL: the import of ", want["file"], " did not load")
		quit(1)
		return
	var root = packed.instance()
	get_root().add_child(root)
	var skeletons = []
	collect(root, "Skeleton", skeletons)
	var meshes = []
	collect(root, "MeshInstance", meshes)
	var players = []
	collect(root, "AnimationPlayer", players)
	var bones = 0
	var name_form = RegEx.new()
	name_form.compile("^tree_\\d+_(seg|leaves|leaf)_\\d+$")
	var odd = []
	for s in skeletons:
		bones += s.get_bone_count()
		for b in range(s.get_bone_count()):
			if name_form.search(s.get_bone_name(b)) == null:
				odd.append(s.get_bone_name(b))
	var skinned = 0
	for m in meshes:
		if m.skin != null:
			skinned += 1
	print("godot_check: Godot ", Engine.get_version_info()["string"], ": ", want["file"])
	print("godot_check:   skeletons ", skeletons.size(), ", bones ", bones, " (file: ", want["joints"], " joints), skinned meshes ", skinned)
	check(skeletons.size() == int(want["trees"]), "skeletons %d, want %d" % [skeletons.size(), int(want["trees"])])
	check(bones == int(want["joints"]), "bones %d, want %d" % [bones, int(want["joints"])])
	check(skinned == int(want["trees"]), "skinned meshes %d, want %d" % [skinned, int(want["trees"])])
	if skeletons.size() > 0 and skeletons[0].get_bone_count() > 1:
		var s0 = skeletons[0]
		print("godot_check:   bone names e.g. ", s0.get_bone_name(0), ", ", s0.get_bone_name(s0.get_bone_count() - 1))
	check(odd.empty(), "%d bone names renamed out of form (collisions?), e.g. %s" % [odd.size(), str(odd.slice(0, 4))])
	check(players.size() == 1, "AnimationPlayers %d, want 1" % players.size())
	if players.size() != 1:
		quit(1)
		return
	var ap = players[0]
	var names = ap.get_animation_list()
	check(names.size() == 1 and names[0] == want["clip"], "clips %s, want [%s]" % [str(names), want["clip"]])
	if names.size() < 1:
		quit(1)
		return
	var anim = ap.get_animation(names[0])
	print("godot_check:   clip '", names[0], "': length ", anim.length, " s, loop ", anim.loop, ", tracks ", anim.get_track_count())
	check(abs(anim.length - float(want["duration"])) < 1e-3, "clip length %f, want %f" % [anim.length, float(want["duration"])])
	check(anim.loop == bool(want["loop"]), "loop flag %s, want %s" % [str(anim.loop), str(want["loop"])])
	check(anim.get_track_count() == bones, "tracks %d, want one per bone (%d)" % [anim.get_track_count(), bones])
	# Play the clip and look at every bone's pose midway: an animated bone is off its rest.
	ap.play(names[0])
	ap.seek(anim.length * 0.5, true)
	var moved = 0
	for s in skeletons:
		for b in range(s.get_bone_count()):
			if s.get_bone_pose(b) != Transform():  # bones without a track keep the identity exactly
				moved += 1
	print("godot_check:   bones the AnimationPlayer moved: ", moved, " of ", bones)
	check(moved == bones, "the AnimationPlayer moved %d of %d bones" % [moved, bones])
	if failures == 0:
		print("godot_check: ok")
	quit(1 if failures > 0 else 0)
