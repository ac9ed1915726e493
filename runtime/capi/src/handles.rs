//! Generation-checked handle tables: what C holds instead of pointers.
//!
//! A handle is a `u64`: the table's tag in the top byte, the slot's generation in the next 24
//! bits and the slot index in the low 32. Freeing a value bumps its slot's generation, so a
//! freed handle, a copy of it, a handle of another table or any made-up number is refused
//! instead of reaching memory: double free and use after free through the API are errors, not
//! undefined behaviour. A slot whose generation would wrap is retired, never reused, so a stale
//! handle can never name a later value. 0 is never a handle (no tag is 0).

const INDEX_BITS: u32 = 32;
const GENERATION_BITS: u32 = 24;
const GENERATION_MASK: u32 = (1 << GENERATION_BITS) - 1;

/// The table is full or the allocator refused to grow it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Full;

#[derive(Debug)]
struct Slot<T> {
    generation: u32,
    value: Option<T>,
}

/// Values of one type, named by handles with this table's tag.
#[derive(Debug)]
pub struct Table<T> {
    tag: u8,
    slots: Vec<Slot<T>>,
    free: Vec<u32>,
}

impl<T> Table<T> {
    /// An empty table whose handles carry `tag` (not 0).
    pub const fn new(tag: u8) -> Self {
        Table {
            tag,
            slots: Vec::new(),
            free: Vec::new(),
        }
    }

    fn handle(&self, index: u32, generation: u32) -> u64 {
        u64::from(self.tag) << (INDEX_BITS + GENERATION_BITS)
            | u64::from(generation) << INDEX_BITS
            | u64::from(index)
    }

    /// The slot index a handle names, if it carries this table's tag and a live generation.
    fn slot(&self, handle: u64) -> Option<usize> {
        if handle >> (INDEX_BITS + GENERATION_BITS) != u64::from(self.tag) {
            return None;
        }
        let index = (handle & u64::from(u32::MAX)) as usize;
        let generation = (handle >> INDEX_BITS) as u32 & GENERATION_MASK;
        let slot = self.slots.get(index)?;
        (slot.generation == generation && slot.value.is_some()).then_some(index)
    }

    /// Stores `value` and returns its handle.
    pub fn insert(&mut self, value: T) -> Result<u64, Full> {
        if let Some(index) = self.free.pop() {
            let Some(slot) = self.slots.get_mut(index as usize) else {
                return Err(Full);
            };
            slot.value = Some(value);
            let generation = slot.generation;
            return Ok(self.handle(index, generation));
        }
        let index = u32::try_from(self.slots.len()).map_err(|_| Full)?;
        self.slots.try_reserve(1).map_err(|_| Full)?;
        // Reserved now, so freeing this slot later can always record it without allocating.
        self.free
            .try_reserve(self.slots.len() + 1)
            .map_err(|_| Full)?;
        self.slots.push(Slot {
            generation: 1,
            value: Some(value),
        });
        Ok(self.handle(index, 1))
    }

    pub fn get(&self, handle: u64) -> Option<&T> {
        let index = self.slot(handle)?;
        self.slots.get(index)?.value.as_ref()
    }

    /// Takes the value out; the handle (and every copy of it) is dead from now on.
    pub fn remove(&mut self, handle: u64) -> Option<T> {
        let index = self.slot(handle)?;
        let slot = self.slots.get_mut(index)?;
        let value = slot.value.take()?;
        slot.generation += 1;
        if slot.generation <= GENERATION_MASK && self.free.len() < self.free.capacity() {
            self.free.push(index as u32);
        }
        Some(value)
    }

    /// Live values.
    #[cfg(test)]
    pub fn len(&self) -> usize {
        self.slots.iter().filter(|s| s.value.is_some()).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_freed_handle_is_dead_and_its_slot_is_reused_under_a_new_generation() {
        let mut t = Table::new(1);
        let a = t.insert("a").unwrap();
        assert_eq!(t.get(a), Some(&"a"));
        assert_eq!(t.remove(a), Some("a"));
        assert_eq!(t.remove(a), None, "double free");
        assert_eq!(t.get(a), None, "use after free");
        let b = t.insert("b").unwrap();
        assert_ne!(a, b);
        assert_eq!(
            a & u64::from(u32::MAX),
            b & u64::from(u32::MAX),
            "same slot"
        );
        assert_eq!(t.get(a), None);
        assert_eq!(t.get(b), Some(&"b"));
        assert_eq!(t.len(), 1);
    }

    #[test]
    fn handles_of_another_table_and_made_up_numbers_are_refused() {
        let mut programs = Table::new(1);
        let mut outputs = Table::new(2);
        let p = programs.insert(1).unwrap();
        let o = outputs.insert(2).unwrap();
        assert_eq!(programs.get(o), None);
        assert_eq!(outputs.get(p), None);
        for h in [0, 1, u64::MAX, p + 1, p ^ 1 << 40, p | 0xFFFF] {
            assert_eq!(programs.get(h), None, "{h:#x}");
        }
        assert_eq!(programs.get(p), Some(&1));
    }

    #[test]
    fn a_slot_is_retired_before_its_generation_wraps() {
        let mut t = Table::new(3);
        let first = t.insert(0u8).unwrap();
        // Run slot 0 to its last generation directly (2^24 frees would take too long).
        t.slots[0].generation = GENERATION_MASK;
        let last = t.handle(0, GENERATION_MASK);
        assert_eq!(t.get(first), None);
        assert_eq!(t.remove(last), Some(0));
        let next = t.insert(1).unwrap();
        assert_eq!(next & u64::from(u32::MAX), 1, "slot 0 is retired");
        assert_eq!(t.get(last), None);
        assert_eq!(
            t.get(t.handle(0, 0)),
            None,
            "a wrapped generation never matches"
        );
    }
}
